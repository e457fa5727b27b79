"""The Hops server: the pipeline's stages as Hops components for Grasshopper and Rhino.Compute."""
