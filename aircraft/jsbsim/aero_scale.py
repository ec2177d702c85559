"""Aerodynamic coefficient scale factors for uncertainty studies on JSBSim's c182 / c172p.

JSBSim's aircraft files have no scale properties, so a scaled model is a modified
copy of the stock aircraft file: each chosen ``<function name="aero/coefficient/NAME">``
gets one more factor ``<value>k</value>`` at the head of its ``<product>`` (a function
whose body is not a product is wrapped in one). JSBSim then computes that
coefficient as ``k × stock``; with ``k = 1.0`` every product is bit-identical to
the stock one (multiplying by 1.0 is exact in IEEE arithmetic), which a test checks
against the stock model.

:func:`scaled_model_dir` writes the copy into a temporary directory that the
plant loads with ``FGFDMExec.load_model_with_paths`` (engines and systems still
come from JSBSim's own directories) and deletes once the model is loaded.
"""

from __future__ import annotations

import contextlib
import functools
import shutil
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

from aircraft.jsbsim.properties import AERO_COEFFICIENT_PREFIX as COEFFICIENT_PREFIX


def jsbsim_root() -> Path:
    import jsbsim

    return Path(jsbsim.get_default_root_dir())


def model_file(aircraft: str) -> Path:
    """The stock aircraft file of JSBSim's ``aircraft`` model."""
    return jsbsim_root() / "aircraft" / aircraft / f"{aircraft}.xml"


def _coefficient(function: ET.Element) -> str | None:
    """The coefficient name of an ``<function name="aero/coefficient/NAME">``, None for any other function."""
    name = function.get("name") or ""
    return name[len(COEFFICIENT_PREFIX):] if name.startswith(COEFFICIENT_PREFIX) else None


@functools.lru_cache(maxsize=None)
def aero_coefficients(aircraft: str) -> tuple[str, ...]:
    """Names of the aerodynamic coefficient functions in the stock model (``CLalpha``, ``Cmq``, ...)."""
    root = ET.parse(model_file(aircraft)).getroot()
    return tuple(name for f in root.iter("function") if (name := _coefficient(f)) is not None)


def scaled_model_xml(aircraft: str, scales: dict[str, float]) -> ET.ElementTree:
    """The stock model's element tree with each coefficient in ``scales`` multiplied by its factor."""
    tree = ET.parse(model_file(aircraft))
    found = {}
    for f in tree.getroot().iter("function"):
        name = _coefficient(f)
        if name not in scales:
            continue
        body = [c for c in f if c.tag != "description"]
        if len(body) != 1:
            raise ValueError(f"{aircraft}: {COEFFICIENT_PREFIX}{name} has {len(body)} expressions, expected one")
        factor = ET.Element("value")
        factor.text = repr(float(scales[name]))
        expr = body[0]
        if expr.tag == "product":
            expr.insert(0, factor)
        else:
            product = ET.Element("product")
            product.extend([factor, expr])
            f.remove(expr)
            f.append(product)
        found[name] = True
    missing = sorted(set(scales) - set(found))
    if missing:
        raise ValueError(f"{aircraft} has no coefficient {missing}; it has {', '.join(aero_coefficients(aircraft))}")
    return tree


@contextlib.contextmanager
def scaled_model_dir(aircraft: str, scales: dict[str, float]):
    """Yield an aircraft directory (``.../aircraft``) holding the scaled copy of ``aircraft``; removed after."""
    tmp = Path(tempfile.mkdtemp(prefix=f"landing-aero-{aircraft}-"))
    try:
        src = model_file(aircraft).parent
        dst = tmp / "aircraft" / aircraft
        shutil.copytree(src, dst)
        scaled_model_xml(aircraft, scales).write(dst / f"{aircraft}.xml", encoding="utf-8", xml_declaration=True)
        yield tmp / "aircraft"
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def load_scaled(fdm, aircraft: str, scales: dict[str, float]) -> bool:
    """Load the scaled copy of ``aircraft`` into ``fdm`` (engines and systems from JSBSim's root)."""
    root = jsbsim_root()
    with scaled_model_dir(aircraft, scales) as aircraft_dir:
        return fdm.load_model_with_paths(aircraft, str(aircraft_dir), str(root / "engine"), str(root / "systems"))
