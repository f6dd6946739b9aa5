"""Shared fixtures: the project's house, and a way to write variants of it for bad-input tests."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
ASSETS = ROOT / "assets"


@pytest.fixture(scope="session")
def house():
    from servicebot.house import load_house

    return load_house()


@pytest.fixture
def house_variant(tmp_path):
    """write(change) -> path of a copy of assets/house.yaml after ``change(data)`` edited its parsed YAML."""

    def write(change, text: str | None = None) -> Path:
        for name in ("objects.yaml",):
            shutil.copy(ASSETS / name, tmp_path / name)
        (tmp_path / "people").mkdir(exist_ok=True)
        for image in (ASSETS / "people").glob("*.jpg"):
            shutil.copy(image, tmp_path / "people" / image.name)
        path = tmp_path / "house.yaml"
        if text is not None:
            path.write_text(text)
            return path
        data = yaml.safe_load((ASSETS / "house.yaml").read_text())
        change(data)
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        return path

    return write
