"""Packages whose public names are imported on first use (PEP 562), so that a light part
(a config class read by the config schema) does not pay for torch or OpenCV."""
from __future__ import annotations

import importlib
import sys
import types


class _LazyPackage(types.ModuleType):
    """A package module that imports ``_lazy_where[name]`` on first access to ``name``."""

    def __getattr__(self, name: str):
        where = self.__dict__.get("_lazy_where", {})
        if name not in where:
            raise AttributeError(f"module {self.__name__!r} has no attribute {name!r}")
        module = importlib.import_module(where[name])
        value = module if name in self._lazy_modules else getattr(module, name)
        setattr(self, name, value)
        return value

    def __dir__(self) -> list[str]:
        return sorted(set(self.__dict__) | set(self._lazy_where))

    def __setattr__(self, name: str, value) -> None:
        # importing a submodule named like one of its functions (vision.train, monitor.frame_terms)
        # binds the function, as an eager ``from .train import train`` did
        if (name in self.__dict__.get("_lazy_where", {}) and name not in self._lazy_modules
                and isinstance(value, types.ModuleType)):
            value = getattr(value, name)
        super().__setattr__(name, value)


def lazy_package(name: str, where: dict[str, str], modules: tuple[str, ...] = ()) -> None:
    """Make package ``name`` import ``where[attr]`` (a module path) on first access to
    ``attr``; the names in ``modules`` are the modules themselves, the others an attribute of
    the same name in that module."""
    package = sys.modules[name]
    package.__class__ = _LazyPackage
    object.__setattr__(package, "_lazy_modules", tuple(modules))
    object.__setattr__(package, "_lazy_where", dict(where))
