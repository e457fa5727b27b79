"""Rhino .3dm files and geometry: reading models, writing results, the RhinoCommon/rhino3dm conversion layer."""
