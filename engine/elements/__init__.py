"""Design elements (seed §3): sleeves and forms as line art along a symmetry.

* :mod:`.lines` — a line as a distance function d(s) (exterior / interior, open / closed)
* :mod:`.sleeve` — sleeves, fitted to portions of guide curves; per-cell-segment sleeves of
  knotwork cords chosen from their turns and joined seamlessly
* :mod:`.form` — forms: anatomy, symmetry, segmentation, pivots
* :mod:`.pose` — posing a form on a guide curve (only stretch segments stretch)
* :mod:`.svg_import` — a designer's SVG line art to a form genotype, safely; reading
  within bounds (:mod:`.svg_parse`), path data and transforms (:mod:`.svg_path`), and
  the limits that bound a document's work (:mod:`.svg_limits`)
* :mod:`.render` — posed forms and sleeved cords as SVG; a form back to SVG
* :mod:`.builtins` — the built-in sleeves and forms (``data/*.json``)
"""

from .builtins import builtin_form, builtin_forms, builtin_sleeve, builtin_sleeves
from .form import Form, form_to_dict
from .lines import ElementError, Line
from .pose import PosedForm, PosedLine, pose
from .render import (
    ElementStyle,
    form_to_svg,
    posed_form_svg_paths,
    render_form_svg,
    render_sleeved_cord,
)
from .sleeve import (
    DEFAULT_SLEEVE_MAPPING,
    Sleeve,
    fit_sleeve,
    segment_turns,
)
from .sleeve_layout import SleevePlan, sleeve_lines, sleeve_plan
from .svg_import import SvgImportError, form_from_svg

__all__ = [
    "DEFAULT_SLEEVE_MAPPING",
    "ElementError",
    "ElementStyle",
    "Form",
    "Line",
    "PosedForm",
    "PosedLine",
    "Sleeve",
    "SleevePlan",
    "SvgImportError",
    "builtin_form",
    "builtin_forms",
    "builtin_sleeve",
    "builtin_sleeves",
    "fit_sleeve",
    "form_from_svg",
    "form_to_dict",
    "form_to_svg",
    "pose",
    "posed_form_svg_paths",
    "render_form_svg",
    "render_sleeved_cord",
    "segment_turns",
    "sleeve_lines",
    "sleeve_plan",
]
