#!/usr/bin/env python3
"""Checks that no command sentence of a test file is a command of a recording.

  check_unseen_wordings.py TEST_SOURCE DATASET_DIR

Every C++ string literal of TEST_SOURCE with at least three words counts as a
test sentence. Sentences are compared after lower-casing, folding the curly
apostrophe and dropping punctuation. Prints the count and each sentence found
in DATASET_DIR/data.json's "command" field (exit 1), or that none is (exit 0).
Nothing is written.
"""
import json
import os
import re
import sys


def norm(text):
    text = text.lower().replace("\u2019", "'")
    return " ".join(re.sub(r"[^a-z0-9' -]", " ", text).split())


def main():
    if len(sys.argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    source, dataset = sys.argv[1], sys.argv[2]
    with open(source, encoding="utf-8") as f:
        literals = re.findall(r'"((?:[^"\\]|\\.)*)"', f.read())
    sentences = sorted({norm(s) for s in literals if len(s.split()) >= 3})
    with open(os.path.join(dataset, "data.json"), encoding="utf-8") as f:
        recorded = {norm(e["command"]) for e in json.load(f)}
    seen = [s for s in sentences if s in recorded]
    print(f"{len(sentences)} test sentences, {len(recorded)} distinct recorded commands, "
          f"{len(seen)} test sentences said in the recording")
    for s in seen:
        print(f"  in the recording: {s}")
    return 1 if seen else 0


if __name__ == "__main__":
    sys.exit(main())
