"""Readers and writers of every file format, the output folder's writer registry."""
