"""Readers and writers: .3dm (rhino3dm), FOLD, report.json and fabrication files."""
