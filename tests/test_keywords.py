"""The env's keywords are declared once, in the core (``zagi.TASK_KEYWORDS``): the stub,
the defaults, the env's docstring and the configuration's ``to_dict`` name the same ones."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from zagi import _core
from zagi.env import DEFAULTS, ZagiLandingEnv, make_task_config

STUB = Path(_core.__file__).with_name("_core.pyi")


def stub_keywords() -> list[str]:
    """The keyword-only parameters of ``LandingTaskConfig.__new__`` in the stub."""
    tree = ast.parse(STUB.read_text())
    cls = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "LandingTaskConfig")
    new = next(n for n in cls.body if isinstance(n, ast.FunctionDef) and n.name == "__new__")
    return [a.arg for a in new.args.kwonlyargs]


def test_the_stub_the_defaults_and_the_docstring_name_the_core_keywords():
    keywords = list(_core.TASK_KEYWORDS)
    assert len(keywords) == len(set(keywords))
    assert stub_keywords() == keywords
    assert list(_core.TASK_DEFAULTS) == keywords and set(DEFAULTS) == set(keywords)
    doc = ZagiLandingEnv.__doc__ or ""
    missing = [k for k in keywords if f"``{k}=" not in doc]
    assert not missing, f"undocumented in ZagiLandingEnv's docstring: {missing}"
    # A configuration writes back every keyword but the preset's name (it holds the items).
    assert set(make_task_config().to_dict()) == set(keywords) - {"plant"}


def test_an_unknown_keyword_is_named_by_the_core():
    with pytest.raises(ValueError, match="glideslope.*unknown keyword"):
        _core.LandingTaskConfig(glideslope=0.05)
