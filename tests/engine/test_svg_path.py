"""Path data read by :func:`engine.elements.svg_path.parse_path`, held to svgelements.

svgelements (vpype's SVG reader) is an independent reading of SVG path data: on
well-formed data our subpaths, sampled at the same parameters, are its segments'
points. Where svgelements goes wrong (each case below, found while weighing it as
our parser), ours must not: that is why the importer keeps its own reader.
"""

from __future__ import annotations

import numpy as np
import pytest
import svgelements as se
from hypothesis import example, given
from hypothesis import strategies as st

from engine.elements.svg_path import SvgImportError, parse_path

STEPS = 24  # parse_path's samples per curve


def svgelements_subpaths(d: str) -> list[tuple[np.ndarray, bool]]:
    """svgelements' segments of ``d`` as parse_path samples them: a line adds its end,
    a curve ``STEPS`` points at equal parameter steps; subpaths of fewer than two
    points are dropped, and a closed one needs three."""
    t = np.linspace(0.0, 1.0, STEPS + 1)[1:]
    out: list[tuple[np.ndarray, bool]] = []
    pts: list[tuple[float, float]] = []

    def flush(closed: bool) -> None:
        if len(pts) >= 2:
            out.append((np.array(pts), closed and len(pts) >= 3))
        pts.clear()

    for seg in se.Path(d):
        if isinstance(seg, se.Move):
            flush(False)
            pts.append((seg.end.x, seg.end.y))
        elif isinstance(seg, se.Close):
            flush(True)
        else:
            if not pts:  # after a closepath: the next subpath starts where that one did
                pts.append((seg.start.x, seg.start.y))
            if isinstance(seg, se.Line) or (isinstance(seg, se.Arc) and seg.sweep == 0):
                pts.append((seg.end.x, seg.end.y))  # an arc between equal points: none
            else:
                pts.extend(map(tuple, seg.npoint(t)))
    flush(False)
    return out


_NUMBERS = st.integers(-200, 200).map(lambda v: f"{v / 10:g}")
_RADII = st.integers(5, 200).map(lambda v: f"{v / 10:g}")
_ARITY = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "Z": 0}
#: The smooth commands only after their own family: svgelements reflects a Q's control
#: into an S (and a C's into a T), where SVG starts them at the current point.
_FOLLOWS = {"S": "CS", "T": "QT"}


@st.composite
def well_formed_path_data(draw) -> str:
    """Path data an editor could write: every command, absolute and relative, with
    its numbers (arcs with radii of 0.5 to 20), smooth curves after their kind."""
    parts = ["M", draw(_NUMBERS), draw(_NUMBERS)]
    last = "M"
    for _ in range(draw(st.integers(1, 8))):
        cmd = draw(st.sampled_from("MLHVCSQTAZ"))
        if cmd in _FOLLOWS and last not in _FOLLOWS[cmd]:
            cmd = "C" if cmd == "S" else "Q"
        written = cmd.lower() if draw(st.booleans()) else cmd
        if cmd == "A":
            args = [draw(_RADII), draw(_RADII), draw(_NUMBERS), str(draw(st.integers(0, 1))),
                    str(draw(st.integers(0, 1))), draw(_NUMBERS), draw(_NUMBERS)]
        else:
            args = [draw(_NUMBERS) for _ in range(_ARITY[cmd])]
        parts += [written, *args]
        last = cmd
    return " ".join(parts)


@example("M0 0 L1 0 L1 1 z l 2 2")  # after a closepath, from where that subpath began
@example("M 1 1 h 2 v 2 H 1 z m 1 1 c 1 1 2 1 3 0 s 2 -1 3 0 q 1 1 2 0 t 2 0 a 2 1 30 1 0 3 3")
@given(well_formed_path_data())
def test_parse_path_reads_path_data_as_svgelements_does(d):
    ours = parse_path(d, steps=STEPS)
    theirs = svgelements_subpaths(d)
    assert [closed for _, closed, _ in ours] == [closed for _, closed in theirs], d
    for (pts, _, _), (ref, _) in zip(ours, theirs, strict=True):
        assert pts.shape == ref.shape, d
        # svgelements finds an arc's sweep by acos, ~1e-8 rad near a half turn
        np.testing.assert_allclose(pts, ref, atol=1e-5, err_msg=d)


def test_a_closepath_then_a_drawing_command_starts_where_the_subpath_began():
    # SVG 1.1 §8.3.3: "the next subpath starts at the same initial point"; the line
    # after the "z" was once dropped (its first point was the line's end).
    for d in ("M0 0 L1 0 L1 1 z L 2 2", "M0 0 L1 0 L1 1 z l 2 2"):
        square, line = parse_path(d)
        assert square.closed and not line.closed
        np.testing.assert_array_equal(line.points, [[0, 0], [2, 2]])


def test_path_data_that_does_not_start_with_a_moveto_is_refused():
    # It was read as a subpath starting at the first command's end, dropping that segment.
    for d in ("L1 1 L2 2", "z M0 0 L1 1", "C 1 1 2 2 3 3", "5 5"):
        with pytest.raises(SvgImportError, match="must start with a moveto"):
            parse_path(d)
    assert parse_path("") == [] and parse_path(" m1 1 2 2")[0].points.tolist() == [[1, 1],
                                                                                   [3, 3]]


# ---------------------------------------------- where svgelements goes wrong


def test_a_nearly_straight_arc_of_a_huge_radius_stays_on_its_chord():
    # svgelements finds the sweep with acos: 8e-9 rad rounds to 0, and with sweep 0
    # it turns that into a whole circle the other way, 2e9 across.
    for sweep in "01":
        (sub,) = parse_path(f"M1 1 A1e9 1e9 0 0 {sweep} 9 1")
        assert np.abs(sub.points[:, 1] - 1.0).max() < 1e-6
        assert sub.points[:, 0].min() >= 1.0 - 1e-6 and sub.points[-1, 0] == pytest.approx(9)
    theirs = se.Path("M1 1 A1e9 1e9 0 0 0 9 1")[-1].npoint(np.linspace(0, 1, 25))
    assert np.abs(theirs).max() > 1e9  # what the importer would have drawn


def test_a_smooth_curve_after_the_other_kind_starts_at_the_current_point():
    # SVG 1.1 §8.3.6-7: S reflects only a C's or an S's control, T only a Q's or a T's;
    # svgelements reflects either kind into either.
    for smooth, explicit in (("M0 0 Q 1 1 2 0 S 3 1 4 0", "M0 0 Q 1 1 2 0 C 2 0 3 1 4 0"),
                             ("M0 0 C 1 1 1 1 2 0 T 4 0", "M0 0 C 1 1 1 1 2 0 Q 2 0 4 0")):
        ((ours, _, turns),) = parse_path(smooth)
        ((expected, _, expected_turns),) = parse_path(explicit)
        np.testing.assert_array_equal(ours, expected)
        np.testing.assert_array_equal(turns, expected_turns)
    (their_s,) = [s for s in se.Path("M0 0 Q 1 1 2 0 S 3 1 4 0") if isinstance(s, se.CubicBezier)]
    assert their_s.control1 != their_s.start  # reflected: (3, -1)


def test_numbers_svg_allows_and_svgelements_refuses_are_read():
    # "3." is a number in SVG's grammar (digit-sequence "."); svgelements stops there.
    ((pts, _, _),) = parse_path("M0 0 L3. 1 L 4 4")
    np.testing.assert_array_equal(pts, [[0, 0], [3, 1], [4, 4]])
    with pytest.raises(ValueError):
        se.Path("M0 0 L3. 1 L 4 4")
