"""Build hook: ship ``_ldlf_gymnasium.pth`` at the top of the wheel (pyproject.toml has the rest).

Gymnasium 1.x has no plugin entry points any more; the ``.pth`` line makes the ``ldlf/…`` ids
known whenever gymnasium is imported (see ``_ldlf_gymnasium.py``).  A ``.pth`` file must sit
directly in site-packages, which package data cannot express.
"""

from __future__ import annotations

from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

PTH = "_ldlf_gymnasium.pth"


class BuildPyWithPth(build_py):
    """``build_py`` that also copies the ``.pth`` file into the root of the build."""

    def run(self) -> None:
        """Build the packages, then copy the ``.pth`` file."""
        super().run()
        self.copy_file(PTH, str(Path(self.build_lib) / PTH), preserve_mode=False)

    def get_outputs(self, include_bytecode: bool = True) -> list[str]:
        """The files built, the ``.pth`` file included (so the wheel's RECORD lists it)."""
        return [*super().get_outputs(include_bytecode), str(Path(self.build_lib) / PTH)]


setup(cmdclass={"build_py": BuildPyWithPth})
