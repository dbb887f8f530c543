#!/usr/bin/python3
"""Expected metric values for tests/eval, computed with scikit-learn + numpy.

  /usr/bin/python3 tests/eval/make_fixtures.py
      regenerates tests/eval/fixtures/sklearn_metrics.json from the fixed
      label vectors defined below (commit the result);
  /usr/bin/python3 tests/eval/make_fixtures.py --cases IN.json --out OUT.json
      computes the same figures for the cases in IN.json (used by the live
      test, which builds its own vectors).

A case is {"name", "y_true": [int], "y_pred": [int], "confidence": [float]}.
Figures: sklearn precision_recall_fscore_support with average="weighted" and
"macro" (zero_division=0, default labels = union of y_true and y_pred),
per-class values over that label set, accuracy_score, and Brier and ECE
(10 equal-width bins, bin = min(floor(conf*10), 9)) with numpy.
"""
import argparse
import json
import os
import sys

import numpy as np
from sklearn.metrics import accuracy_score, precision_recall_fscore_support


def ece(conf, correct, bins=10):
    conf = np.clip(np.asarray(conf, dtype=float), 0.0, 1.0)
    correct = np.asarray(correct, dtype=float)
    n = len(conf)
    if n == 0:
        return 0.0
    idx = np.minimum(np.floor(conf * bins).astype(int), bins - 1)
    total = 0.0
    for b in range(bins):
        m = idx == b
        if m.any():
            total += m.sum() / n * abs(correct[m].mean() - conf[m].mean())
    return float(total)


def figures(case):
    yt = np.asarray(case["y_true"], dtype=int)
    yp = np.asarray(case["y_pred"], dtype=int)
    conf = np.asarray(case["confidence"], dtype=float)
    correct = (yt == yp).astype(float)
    labels = sorted(set(yt.tolist()) | set(yp.tolist()))
    out = {"name": case["name"]}
    for avg in ("weighted", "macro"):
        p, r, f, _ = precision_recall_fscore_support(yt, yp, average=avg, zero_division=0)
        out[avg] = {"precision": float(p), "recall": float(r), "f1": float(f)}
    p, r, f, s = precision_recall_fscore_support(yt, yp, labels=labels, average=None, zero_division=0)
    out["per_class"] = {str(l): {"precision": float(p[i]), "recall": float(r[i]), "f1": float(f[i]),
                                 "support": int(s[i])} for i, l in enumerate(labels)}
    out["accuracy"] = float(accuracy_score(yt, yp))
    out["brier"] = float(np.mean((conf - correct) ** 2))
    out["ece"] = ece(conf, correct)
    return out


def fixed_cases():
    rng = np.random.RandomState(20250415)
    cases = []
    # 1. A realistic 12-class run: mostly right, some confusions.
    yt = rng.randint(0, 12, size=120)
    yp = np.where(rng.rand(120) < 0.75, yt, rng.randint(0, 12, size=120))
    cases.append(("realistic_12_class", yt, yp))
    # 2. Imbalanced like the dataset: lots of level ground (4), few ladders.
    yt = np.array([4] * 30 + [5] * 10 + [0] * 3 + [2] * 3 + [10] * 4)
    yp = yt.copy()
    yp[:5] = 5
    yp[30:33] = 4
    yp[40] = 1
    yp[43:46] = 3
    cases.append(("imbalanced", yt, yp))
    # 3. A class that is never predicted (class 2), and one predicted but absent from y_true (class 7).
    yt = np.array([0, 0, 1, 1, 2, 2, 2, 3])
    yp = np.array([0, 1, 1, 1, 0, 3, 7, 3])
    cases.append(("never_predicted_and_absent", yt, yp))
    # 4. One class only, all right.
    cases.append(("one_class_all_right", np.array([4] * 6), np.array([4] * 6)))
    # 5. One class in y_true, predictions spread.
    cases.append(("one_true_class", np.array([9] * 5), np.array([9, 8, 9, 4, 4])))
    # 6. Everything wrong.
    cases.append(("all_wrong", np.array([0, 1, 2, 3]), np.array([1, 2, 3, 0])))
    out = []
    for name, yt, yp in cases:
        conf = np.round(rng.uniform(0.05, 0.99, size=len(yt)), 4)
        conf[:2] = [1.0, 0.0][: len(conf[:2])]  # bin edges are exercised
        out.append({"name": name, "y_true": yt.tolist(), "y_pred": yp.tolist(), "confidence": conf.tolist()})
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases")
    ap.add_argument("--out")
    a = ap.parse_args()
    if a.cases:
        with open(a.cases) as f:
            cases = json.load(f)
        result = [figures(c) for c in cases]
        out = a.out
    else:
        cases = fixed_cases()
        result = [dict(figures(c), y_true=c["y_true"], y_pred=c["y_pred"], confidence=c["confidence"])
                  for c in cases]
        out = a.out or os.path.join(os.path.dirname(os.path.abspath(__file__)), "fixtures", "sklearn_metrics.json")
    import sklearn
    doc = {"generator": "tests/eval/make_fixtures.py", "sklearn_version": sklearn.__version__, "cases": result}
    with open(out, "w") as f:
        json.dump(doc, f, indent=1, sort_keys=True)
        f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
