"""safeplan do SCENE "COMMAND" --out DIR: interprets an English command in the scene file's
world (its [[objects]] and people, docs/commands.md), prints the task in words, then plans
it as ``safeplan plan`` plans a file's task (segments pipelined, the first one ready first)
and writes the same outputs into DIR, with the command in task.json. The scene's own [task],
if any, is not used. ``--dry-run`` prints the task and plans nothing.

A word the interpreter cannot resolve is one line on standard error, naming it ("no object
'cupp'; did you mean 'cup'?"), exit status 1."""

from __future__ import annotations

import argparse

from ..command import interpret
from ..scene import load_scene
from . import command, plain
from .plan import add_output_options, plan_and_write


@command("do")
def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="safeplan do", description=plain(__doc__))
    parser.add_argument("scene", help="scene file (TOML)")
    parser.add_argument("text", metavar="COMMAND", help='e.g. "hand the red cup to Anna"')
    parser.add_argument(
        "--dry-run", action="store_true", help="print the task in words; plan nothing"
    )
    add_output_options(parser, out_required=False)
    args = parser.parse_args(argv)
    if args.out is None and not args.dry_run:
        parser.error("the following arguments are required: --out (or --dry-run)")
    sf = load_scene(args.scene)
    task = interpret(sf, args.text)
    print(task.describe())
    if args.dry_run:
        return 0
    return plan_and_write(sf, task.segments, args, {"command": args.text}, "command.segments")
