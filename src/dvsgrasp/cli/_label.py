"""``dvsgrasp label``: propose a grasp axis per window of a real recording, then apply a person's corrections."""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path
from typing import Any

from ..errors import DvsGraspError
from ._types import add_layout_args, layout_kwargs, window_size


def register(sub: Any) -> None:
    p = sub.add_parser(
        "label",
        help="label real windows: propose an axis per window, write a contact sheet, apply corrections",
        description=(
            "First call (no LABELS file yet): propose a grasp axis for every window of N events (window k = events "
            "[kN, (k+1)N)), write LABELS.json and a contact sheet (index.html + PNG pages) with every window and "
            "its proposed axis. Check every tile by eye, write the corrections into a text file "
            "(reject RANGES REASON / set RANGES ANGLE / use RANGES blob|line|prst|pca / hand RANGES), and "
            "call again with --corrections: they are applied on top of the proposals and recorded in the file. "
            "Labels name the recording by SHA-256; another file is refused."
        ),
    )
    p.add_argument("file", metavar="FILE", help="the recording")
    p.add_argument("--out", required=True, metavar="LABELS.json", help="the label file (read if it exists)")
    p.add_argument("--class", dest="class_name", metavar="NAME",
                   help="Table I class the object stands for (needed for new labels), e.g. pen")
    p.add_argument("--object", metavar="TEXT", help="what the object really is, e.g. 'mechanical pencil'")
    p.add_argument("--window", type=window_size, default=None, metavar="N",
                   help="events per window of new labels (default 2000; existing labels keep theirs)")
    p.add_argument("--corrections", metavar="FILE", help="a person's corrections to apply")
    p.add_argument("--sheet", metavar="DIR", help="contact sheet folder (default dvsgrasp-label/<file stem>)")
    p.add_argument("--data", metavar="DIR",
                   help="real-data folder the labels name the recording relative to (default $DVSGRASP_REAL_DATA "
                        "or ../shared/data/real)")
    p.add_argument("--force", action="store_true", help="propose anew over an existing label file")
    add_layout_args(p)
    p.set_defaults(func=cmd_label)


def cmd_label(args: argparse.Namespace) -> int:
    from .. import labels as L
    from ..io import read_events

    out = Path(args.out)
    layout = layout_kwargs(args)
    existing = out.is_file() and not args.force
    if existing:
        labels = L.read_labels(out, args.file)  # refuses another recording
        layout = layout or dict(labels.recording.get("layout", {}))
        if args.window is not None and labels.window_size != args.window:
            raise DvsGraspError(f"{out}: labels are for windows of {labels.window_size} events, not {args.window}")
        if args.corrections is None and args.class_name is not None:
            raise DvsGraspError(f"{out} exists: give --corrections to apply, or --force to propose anew")
    if "sensor_size" in layout:
        layout["sensor_size"] = tuple(layout["sensor_size"])
    rec = read_events(args.file, **layout)
    if not existing:
        if args.class_name is None:
            raise DvsGraspError("new labels need --class NAME (the Table I class the object stands for)")
        labels = L.new_labels(args.file, rec, args.class_name, args.object, args.window or 2000, args.data, layout)
        kinds = Counter(w.rule for w in labels.windows)
        print(f"{args.file}: proposed {len(labels.windows)} windows ({', '.join(f'{k} {v}' for k, v in sorted(kinds.items()))}); "
              f"{sum(w.review for w in labels.windows)} flagged for review")
    if args.corrections is not None:
        try:
            text = Path(args.corrections).read_text(encoding="utf-8")
        except UnicodeDecodeError:
            raise DvsGraspError(f"{args.corrections}: not a UTF-8 text file of corrections") from None
        labels = L.apply_corrections(labels, L.parse_corrections(text, args.corrections), Path(args.corrections).name,
                                     text)
        h = labels.history[-1]
        print(f"{args.corrections}: {h['windows_changed']} windows changed; {len(labels.labelled)} labelled, "
              f"{h['rejected']} rejected, {h['angle_corrected']} angles corrected, hand in view in {h['hand_in_view']}")
    L.write_labels(out, labels)
    sheet = Path(args.sheet) if args.sheet else Path("dvsgrasp-label") / Path(args.file).stem
    page = L.write_sheets(rec, labels, sheet)
    print(f"labels: {out}\ncontact sheet: {page}")
    return 0
