"""``workbench examples [--copy DIR] [--force]``: the example files shipped with the package."""
from __future__ import annotations

from ..errors import InputError

__all__ = ["register"]


def cmd_examples(args) -> int:
    from ..shipped import copy_examples, example_names, example_path

    if args.copy:
        try:
            files = copy_examples(args.copy, force=args.force)
        except FileExistsError as exc:
            raise InputError(str(exc), key="--copy") from None
        print(f"copied {len(files)} files into {args.copy}")
        return 0
    for name in example_names():
        print(f"{name:<36} {example_path(name)}")
    return 0


def register(sub) -> None:
    """Add the ``examples`` command to the parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommand parsers.
    """
    e = sub.add_parser("examples", help="list the shipped example files, or copy them",
                       description="List the example systems and certificates shipped with the package (with "
                                   "their paths), or copy them into a folder to edit.")
    e.add_argument("--copy", metavar="DIR", help="copy every example into DIR (created if missing)")
    e.add_argument("--force", action="store_true", help="with --copy: overwrite files that exist")
    e.set_defaults(func=cmd_examples)
