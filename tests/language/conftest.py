"""Fixtures for the language tests: the SR4C model and the shipped programs folder."""

from pathlib import Path

import pytest

from controller.language import ProgramLibrary
from controller.robot import load_robot

PROGRAMS = Path(__file__).resolve().parents[2] / "programs"


@pytest.fixture(scope="session")
def robot():
    return load_robot("sr4c")


@pytest.fixture(scope="session")
def library(robot):
    return ProgramLibrary(PROGRAMS, robot)


@pytest.fixture
def folder(tmp_path, robot):
    """An empty programs folder and its library: write files with ``folder.write(name, text)``."""

    class Folder:
        path = tmp_path
        lib = ProgramLibrary(tmp_path, robot)

        def write(self, name: str, text: str) -> Path:
            p = tmp_path / f"{name}.prg"
            p.write_text(text, encoding="utf-8")
            return p

    return Folder()
