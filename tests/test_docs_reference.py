"""docs/reference/config.md is generated from the configuration schema and must match it."""
from __future__ import annotations

import dataclasses
import importlib.util
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

pytest.importorskip("hydra")


def _generator():
    spec = importlib.util.spec_from_file_location("gen_config_reference",
                                                  REPO / "tools" / "gen_config_reference.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module          # dataclasses look their module up by name
    spec.loader.exec_module(module)
    return module


gen = _generator()


def _leaf_keys(cls, prefix=""):
    """Every scalar key under ``cls``, walked independently of the generator."""
    import typing
    keys = []
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        t = hints[f.name]
        if dataclasses.is_dataclass(t):
            keys += _leaf_keys(t, f"{prefix}{f.name}.")
        elif typing.get_origin(t) is dict and dataclasses.is_dataclass(typing.get_args(t)[1]):
            keys += _leaf_keys(typing.get_args(t)[1], f"{prefix}{f.name}.<name>.")
        else:
            keys.append(prefix + f.name)
    return keys


def test_config_reference_is_up_to_date():
    committed = (REPO / "docs" / "reference" / "config.md").read_text(encoding="utf-8")
    fresh = gen.render(gen.root_config())
    assert committed == fresh, ("docs/reference/config.md is out of date: "
                                "run python tools/gen_config_reference.py")


def test_config_reference_lists_every_key_once():
    text = gen.render(gen.root_config())
    for key in _leaf_keys(gen.root_config()):
        assert text.count(f"| `{key}` |") == 1, key


def test_allowed_range_is_the_validators_own_bound():
    from afrlift.elevator import SceneConfig
    from afrlift.vision import TrainConfig
    # SceneConfig.pulley_radius: require_number(..., 0.05, 3.0, sentence=False); TrainConfig.threshold: (0, 1).
    assert gen.allowed_range(SceneConfig, "pulley_radius", float) == "[0.05, 3.0]"
    assert gen.allowed_range(SceneConfig, "mode", str) == "one of ('head', 'full')"
    assert gen.allowed_range(TrainConfig, "threshold", float) == "(0.0, 1.0)"
    with pytest.raises(ValueError, match=r"pulley_radius' = 9 is not allowed; allowed: a number in \[0.05, 3.0\]"):
        SceneConfig(pulley_radius=9)


def test_docstring_entries_split_one_text_per_field():
    from afrlift.vision import TrainConfig
    lead, texts = gen.docstring_entries(TrainConfig)
    assert lead == "One training run."
    assert texts["lr_min"] == texts["lr_step"] == "Schedule parameters."
    assert texts["patience"].startswith("Epochs without a better test dice")


def test_check_mode_reports_a_stale_page(tmp_path):
    stale = tmp_path / "config.md"
    stale.write_text("# stale\n", encoding="utf-8")
    assert gen.main(["--check", "--out", str(stale)]) == 1
    assert gen.main(["--out", str(stale)]) == 0
    assert gen.main(["--check", "--out", str(stale)]) == 0
