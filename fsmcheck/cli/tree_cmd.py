"""``fsmcheck tree FILE MACHINE --inputs SEQ``: the computation tree for an input sequence."""

from __future__ import annotations

import argparse
import json
import sys

from ..analyses.tree import DEFAULT_MAX_NODES, computation_tree
from ..engine.limits import limit_text
from ..errors import Diagnostic, FsmUsageError
from ..lang.loader import load_file
from ..render.diagram import render_dot
from ..render.tree import tree_dot, tree_text
from . import exit_codes
from .limits import add_max_memory, limits_of
from .render_cmd import check_writable, output_format, write_output
from .run_cmd import add_input_arguments, read_sequence
from .subject import FILE_HELP, add_machine_argument, subject_name

FORMATS = ("text", "json", "dot", "svg", "png")
_EXTENSIONS = {"txt": "text", "text": "text", "json": "json", "dot": "dot", "gv": "dot",
               "svg": "svg", "png": "png"}


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("tree", help="the computation tree for an input sequence",
                       description="Unfold every trace of MACHINE on the input sequence: "
                                   "nodes are states, edges 'input / output' (Figure 1.8). "
                                   "Exit 3 when --max-nodes, --timeout or --max-memory "
                                   "cuts the tree (the partial tree is still written).")
    p.add_argument("file", metavar="FILE", help=FILE_HELP)
    add_machine_argument(p)
    add_input_arguments(p)
    p.add_argument("--format", choices=FORMATS, default=None,
                   help="text (default), json, dot, svg or png; -o's extension also picks it")
    p.add_argument("-o", "--output", metavar="OUT", help="output file (default: stdout)")
    p.add_argument("--max-nodes", type=int, default=DEFAULT_MAX_NODES, metavar="N",
                   help=f"unfold at most N nodes (default {DEFAULT_MAX_NODES})")
    p.add_argument("--timeout", type=float, default=None, metavar="SECONDS",
                   help="stop unfolding after SECONDS (exit 3)")
    add_max_memory(p)
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    if args.max_nodes < 1:
        raise FsmUsageError(Diagnostic(f"--max-nodes must be at least 1, got {args.max_nodes}"))
    if args.output is not None and args.format is None:
        ext = args.output.rsplit(".", 1)[-1].lower() if "." in args.output else ""
        args.format = _EXTENSIONS.get(ext)
        if args.format is None:
            output_format(args.output, None, FORMATS, "text")  # raises the usual message
    fmt = args.format or "text"
    check_writable(args.output)
    spec = load_file(args.file)
    machine = spec.machine(subject_name(spec, args.machine, "tree", "unfold"))
    inputs = read_sequence(args, machine)
    limits = limits_of(args)
    tree = computation_tree(machine, inputs, args.max_nodes, limits)
    data: str | bytes
    if fmt == "text":
        data = tree_text(tree) + "\n"
    elif fmt == "json":
        # The JSON nests three containers per level; a deep tree needs a deeper stack
        # than Python's default for the encoder.
        depth = len(inputs) * 3 + 100
        if depth > sys.getrecursionlimit():
            sys.setrecursionlimit(depth)
        # Indentation grows with depth: a long input sequence would give a file quadratic
        # in its length, so deep trees are written compact.
        data = json.dumps(tree.to_json(), indent=2 if len(inputs) <= 64 else None) + "\n"
    else:
        dot = tree_dot(tree)
        data = dot if fmt == "dot" else render_dot(dot, fmt)
    write_output(args.output, data, fmt)
    if tree.truncated:
        if tree.limit == "max-nodes":
            print(f"fsmcheck: the tree was cut at {tree.size} nodes (--max-nodes "
                  f"{args.max_nodes}); raise --max-nodes to unfold it all", file=sys.stderr)
        else:
            print(f"fsmcheck: the tree was cut at {tree.size} nodes by "
                  f"{limit_text(tree.limit, limits)}", file=sys.stderr)
        return exit_codes.INCONCLUSIVE
    return exit_codes.OK
