"""Every public function, class and method of quadctl._core says what it does (not only pybind's
auto-generated signature or enum member list)."""
import re

import pytest

from quadctl import _core as c


def own_doc(obj, name):
    """The docstring without pybind's generated parts: signature lines and an enum's member list."""
    doc = obj.__doc__ or ""
    doc = doc.split("Members:")[0] if isinstance(obj, type) and hasattr(obj, "__members__") else doc
    lines = [ln for ln in doc.splitlines()
             if not re.match(rf"\s*(\d+\.\s*)?{re.escape(name)}\(.*\)( -> .*)?$", ln)
             and ln.strip() != "Overloaded function."]
    return "\n".join(lines).strip()


def public_items():
    for name in dir(c):
        obj = getattr(c, name)
        if name.startswith("_") or not (callable(obj) or isinstance(obj, type)):
            continue
        yield name, obj, name
        if isinstance(obj, type) and not issubclass(obj, BaseException):
            members = getattr(obj, "__members__", {})
            for attr, value in vars(obj).items():
                if attr.startswith("_") or attr in members or isinstance(value, property):
                    continue
                if callable(value) or isinstance(value, staticmethod):
                    yield f"{name}.{attr}", getattr(obj, attr), attr


ITEMS = list(public_items())


def test_the_module_has_the_expected_items():
    names = {n for n, _, _ in ITEMS}
    # a broken discovery would make the test below vacuous
    assert {"gait_from_name", "wrap_angle", "CirclePath", "StepCurve.evaluate_at_time",
            "QuadrupedModel.from_string", "Gait", "IkError"} <= names
    assert len(ITEMS) > 60


@pytest.mark.parametrize("name,obj,short", ITEMS, ids=[n for n, _, _ in ITEMS])
def test_has_a_docstring(name, obj, short):
    assert own_doc(obj, short), f"quadctl._core.{name} has no docstring of its own"
