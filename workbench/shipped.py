"""The example files shipped with the package (``workbench/examples``), found with :mod:`importlib.resources` so
that they work from a wheel as well as from a checkout (where ``examples/`` links to the same folder).

``workbench examples`` lists them; ``workbench examples --copy DIR`` copies them for editing.
"""
from __future__ import annotations

import shutil
from importlib import resources
from pathlib import Path

__all__ = ["example_names", "example_path", "copy_examples"]


def _folder():
    return resources.files("workbench").joinpath("examples")


def example_names() -> list[str]:
    """The shipped example files, sorted.

    Returns
    -------
    list of str
        File names such as ``section6.toml``.
    """
    return sorted(f.name for f in _folder().iterdir() if f.name.endswith((".toml", ".json")))


def example_path(name: str) -> Path:
    """The path of a shipped example file.

    Parameters
    ----------
    name : str
        A file name from :func:`example_names` (``section6.toml``).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    FileNotFoundError
        When no shipped example has that name (the message lists them).
    """
    f = _folder().joinpath(name)
    if not f.is_file():
        raise FileNotFoundError(f"no shipped example {name!r}; the examples are: {', '.join(example_names())}")
    return Path(str(f))


def copy_examples(dest: str | Path, *, force: bool = False) -> list[Path]:
    """Copy every shipped example into ``dest`` (created if missing).

    Parameters
    ----------
    dest : str or pathlib.Path
        The target folder.
    force : bool
        Overwrite files that exist; without it an existing file is an error and nothing is copied.

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    FileExistsError
        When a target file exists and ``force`` is false.
    """
    dest = Path(dest)
    targets = [dest / name for name in example_names()]
    clash = [t for t in targets if t.exists()]
    if clash and not force:
        raise FileExistsError(f"{clash[0]} exists (use --force to overwrite)")
    dest.mkdir(parents=True, exist_ok=True)
    for name, target in zip(example_names(), targets):
        shutil.copyfile(example_path(name), target)
    return targets
