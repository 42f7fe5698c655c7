"""List the built-in scenarios."""
from __future__ import annotations


def add_arguments(p):
    p.add_argument("--show", metavar="NAME", help="print one built-in scenario as JSON")


def main(args):
    import json

    from uavdaa.cli.errors import UserError
    from uavdaa.scenario.builtin import builtin_dict, builtin_names

    if args.show:
        d = builtin_dict(args.show)
        if d is None:
            raise UserError(f"{args.show}: no such built-in scenario (see 'uavdaa scenarios')")
        print(json.dumps(d, indent=2))
        return 0
    names = builtin_names()
    w = max(len(n) for n, _ in names)
    for n, about in names:
        print(f"{n:<{w}}  {about}")
    return 0
