"""Coverage for atheris from chosen modules only: instrument_all() walks every loaded module, and with trimesh,
scipy and scikit-image loaded that takes minutes (the C++ extension is not instrumented either way)."""

from __future__ import annotations

import inspect
import sys
from types import ModuleType

import atheris


def instrument_modules(*names: str) -> None:
    """Instrument every function and method defined in the named (already imported) modules."""
    for name in names:
        module: ModuleType = sys.modules[name]
        for attribute, value in list(vars(module).items()):
            if inspect.isfunction(value) and value.__module__ == name:
                setattr(module, attribute, atheris.instrument_func(value))
            elif inspect.isclass(value) and value.__module__ == name:
                for method_name, method in list(vars(value).items()):
                    if inspect.isfunction(method):
                        setattr(value, method_name, atheris.instrument_func(method))
