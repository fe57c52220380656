"""Guide curves: the sampled-curve convention, curvature dynamics and standard segments."""

from engine.curves.anchors import anchor_classes
from engine.curves.assemble import CordCurve, cord_curve, cord_curves, cord_segments
from engine.curves.dynamics import Pose, Segment, wrap_angle
from engine.curves.fit import fit_segment
from engine.curves.sampled import SampledCurve, rotate_left
from engine.curves.segments import (
    CHAIN,
    CROSS,
    END,
    SINGLE,
    TIP,
    WALL,
    WALL_END,
    CanonicalSamples,
    SegmentStyle,
    canonical_samples,
    canonical_segment,
    corner_curvatures,
)
from engine.curves.tips import Tips, tip_point

__all__ = [
    "CHAIN",
    "CROSS",
    "END",
    "SINGLE",
    "TIP",
    "WALL",
    "WALL_END",
    "CanonicalSamples",
    "CordCurve",
    "Pose",
    "SampledCurve",
    "Segment",
    "SegmentStyle",
    "Tips",
    "anchor_classes",
    "canonical_samples",
    "canonical_segment",
    "cord_curve",
    "cord_curves",
    "cord_segments",
    "corner_curvatures",
    "fit_segment",
    "rotate_left",
    "tip_point",
    "wrap_angle",
]
