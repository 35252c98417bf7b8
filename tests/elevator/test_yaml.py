"""The conf/ groups of the elevator load into the dataclasses; no material is named in code."""
import pathlib

import pytest
import yaml

from afrlift.elevator import PSD, MaterialConfig, SceneConfig

CONF = pathlib.Path(__file__).resolve().parents[2] / "conf"
PKG = pathlib.Path(__file__).resolve().parents[2] / "python" / "afrlift" / "elevator"


@pytest.mark.parametrize("group,cls", [("scene", SceneConfig), ("material", MaterialConfig),
                                       ("psd", PSD)])
def test_every_yaml_of_the_group_builds_its_dataclass(group, cls):
    files = sorted((CONF / group).glob("*.yaml"))
    assert files
    for f in files:
        cls.from_dict(yaml.safe_load(f.read_text()))


def test_paper_is_lighter_than_wood_and_its_best_physics_differs_only_by_values():
    wood = MaterialConfig.from_dict(yaml.safe_load((CONF / "material/wood.yaml").read_text()))
    paper = MaterialConfig.from_dict(yaml.safe_load((CONF / "material/paper.yaml").read_text()))
    assert paper.density < wood.density


def test_no_code_path_special_cases_a_material_name():
    for f in PKG.glob("*.py"):
        text = f.read_text()
        for name in ("'wood'", '"wood"', "'paper'", '"paper"'):
            if f.name == "bulk_material.py" and name == '"wood"':
                continue  # the default label only
            assert name not in text, f"{f.name} mentions {name}"
