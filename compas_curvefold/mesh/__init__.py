"""The strip mesh between crease curves, its topology and its face-by-face flat layout."""

from compas_curvefold.mesh.layout import central_face
from compas_curvefold.mesh.layout import counter_clockwise
from compas_curvefold.mesh.layout import lay_out_faces
from compas_curvefold.mesh.layout import layout_face
from compas_curvefold.mesh.layout import planar_frames
from compas_curvefold.mesh.strip import BOUNDARY
from compas_curvefold.mesh.strip import CREASE
from compas_curvefold.mesh.strip import RULING
from compas_curvefold.mesh.strip import StripMesh
from compas_curvefold.mesh.strip import strip_mesh
from compas_curvefold.mesh.strip import strip_topology
from compas_curvefold.mesh.strip import untouched_strip
from compas_curvefold.mesh.topology import boundary_vertices
from compas_curvefold.mesh.topology import crease_hinges
from compas_curvefold.mesh.topology import edge_faces_for
from compas_curvefold.mesh.topology import edges_from_faces
from compas_curvefold.mesh.topology import face_areas_signed
from compas_curvefold.mesh.topology import face_normals
from compas_curvefold.mesh.topology import hinges

__all__ = [
    "planar_frames",
    "lay_out_faces",
    "central_face",
    "counter_clockwise",
    "layout_face",
    "BOUNDARY",
    "CREASE",
    "RULING",
    "StripMesh",
    "strip_topology",
    "strip_mesh",
    "untouched_strip",
    "edges_from_faces",
    "edge_faces_for",
    "boundary_vertices",
    "face_normals",
    "face_areas_signed",
    "crease_hinges",
    "hinges",
]
