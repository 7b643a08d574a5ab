"""`momas sniff`: the message exchange recorded by `momas run --sniff` (JADE's Sniffer, in text)."""

from __future__ import annotations

import argparse

from momas.sniffer import parse_rounds, read_sniff, sequence_text


def register(commands) -> None:
    sniff = commands.add_parser("sniff", help="print the message sequence recorded by momas run --sniff")
    sniff.add_argument("path", metavar="PATH", help="a JSON-lines file written by momas run --sniff")
    sniff.add_argument("--rounds", metavar="A-B", help="only these Contract-Net rounds (A-B or A)")
    sniff.set_defaults(handler=cmd_sniff)


def cmd_sniff(args: argparse.Namespace) -> int:
    rounds = parse_rounds(args.rounds) if args.rounds else None
    print(sequence_text(read_sniff(args.path), rounds), end="")
    return 0
