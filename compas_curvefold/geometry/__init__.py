"""Geometry of a design: NURBS evaluation, target surfaces, crease curves and 2D crease patterns."""

from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.geometry.curves import CurveSet
from compas_curvefold.geometry.curves import polyline_gap
from compas_curvefold.geometry.curves import prepare_creases
from compas_curvefold.geometry.curves import segment_distances
from compas_curvefold.geometry.nurbs import MAX_LENGTH_SPANS
from compas_curvefold.geometry.nurbs import NurbsCurve
from compas_curvefold.geometry.nurbs import NurbsCurveData
from compas_curvefold.geometry.nurbs import NurbsSurface
from compas_curvefold.geometry.nurbs import NurbsSurfaceData
from compas_curvefold.geometry.nurbs import SampleGrid
from compas_curvefold.geometry.nurbs import closest_uv_newton
from compas_curvefold.geometry.nurbs import interpolate_curve
from compas_curvefold.geometry.nurbs import interpolate_surface
from compas_curvefold.geometry.nurbs import reverse_u
from compas_curvefold.geometry.pattern import FAMILIES
from compas_curvefold.geometry.pattern import SAMPLES
from compas_curvefold.geometry.pattern import CreasePattern
from compas_curvefold.geometry.pattern import concentric_arcs
from compas_curvefold.geometry.pattern import concentric_rings
from compas_curvefold.geometry.pattern import crease_pattern
from compas_curvefold.geometry.pattern import flow_along_surface
from compas_curvefold.geometry.pattern import parallel_waves
from compas_curvefold.geometry.pattern import pattern_to_uv
from compas_curvefold.geometry.surfaces import HyparSurface
from compas_curvefold.geometry.surfaces import NurbsTargetSurface
from compas_curvefold.geometry.surfaces import bump
from compas_curvefold.geometry.surfaces import cylinder
from compas_curvefold.geometry.surfaces import saddle
from compas_curvefold.geometry.surfaces import saddle_bump
from compas_curvefold.geometry.surfaces import surface_from_name

__all__ = [
    "CreaseCurve",
    "CurveSet",
    "segment_distances",
    "polyline_gap",
    "prepare_creases",
    "NurbsCurveData",
    "NurbsSurfaceData",
    "MAX_LENGTH_SPANS",
    "NurbsCurve",
    "NurbsSurface",
    "SampleGrid",
    "closest_uv_newton",
    "interpolate_curve",
    "interpolate_surface",
    "reverse_u",
    "SAMPLES",
    "CreasePattern",
    "parallel_waves",
    "concentric_rings",
    "concentric_arcs",
    "FAMILIES",
    "crease_pattern",
    "pattern_to_uv",
    "flow_along_surface",
    "NurbsTargetSurface",
    "HyparSurface",
    "saddle",
    "bump",
    "saddle_bump",
    "cylinder",
    "surface_from_name",
]
