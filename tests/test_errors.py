"""One error hierarchy (issue 24, item 3): every exception class the package defines descends from
``WisardqError``, and the command line turns each into its exit code and a one-line message."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import pytest

import wisardq
from wisardq import errors
from wisardq.cli import main
from wisardq.errors import EXIT_DISK, EXIT_USAGE, WisardqError


def defined_exceptions() -> list[type[BaseException]]:
    """Every exception class defined (not only imported) in any module of the package."""
    found = []
    for info in pkgutil.walk_packages(wisardq.__path__, "wisardq."):
        if info.name.endswith("__main__"):
            continue
        module = importlib.import_module(info.name)
        for _, obj in inspect.getmembers(module, inspect.isclass):
            if issubclass(obj, BaseException) and obj.__module__ == module.__name__:
                found.append(obj)
    return found


def test_every_exception_the_package_defines_descends_from_the_one_base():
    found = defined_exceptions()
    assert {e.__name__ for e in found} >= {"UsageError", "KnowledgeError", "WorldError", "SpecError", "FileRefused",
                                           "BindError", "ProtocolError", "DiskError", "TargetBusy"}  # fmt: skip
    strays = [f"{e.__module__}.{e.__qualname__}" for e in found if not issubclass(e, WisardqError)]
    assert strays == []


def test_they_are_defined_in_one_place_and_keep_their_old_homes():
    assert {e.__module__ for e in defined_exceptions()} == {"wisardq.errors"}
    from wisardq.files.safe_read import FileRefused
    from wisardq.knowledge import KnowledgeError
    from wisardq.sim.world import WorldError

    assert (FileRefused, KnowledgeError, WorldError) == (errors.FileRefused, errors.KnowledgeError, errors.WorldError)


@pytest.mark.parametrize("error", [e for e in vars(errors).values() if isinstance(e, type) and
                                   issubclass(e, WisardqError) and e is not errors.WorldError])  # fmt: skip
def test_the_command_line_reports_each_with_its_exit_code(monkeypatch, capsys, error):
    from wisardq.cli.commands import worlds

    def failing(args):
        raise error("the message names what was wrong")

    monkeypatch.setattr(worlds, "run", failing)
    code = main(["worlds"])
    err = capsys.readouterr().err
    assert code == (EXIT_DISK if issubclass(error, errors.DiskError) else EXIT_USAGE)
    assert err == "wisardq worlds: error: the message names what was wrong\n"
