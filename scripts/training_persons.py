#!/usr/bin/env python3
"""Collects the MHT figures of cross-subject experiments into one results file
for the comparison of training sets (docs/RESULTS.md, "More training persons").

Usage: scripts/training_persons.py OUT.json LABEL=EXPERIMENT/results.json ...

Each EXPERIMENT is the output folder of `llctrack experiment --cross-subject`;
its folds may have one or more training persons (a cross-subject run over the
clips of two persons has folds with one training person each). OUT.json holds,
per experiment, its label, command, provenance and protocol, and per fold the
test person, the training persons, the MHT summary (results.json's, unchanged;
also the MHT's pooled summary over the folds)
and every MHT run's clip, camera, mean error and decomposition. Per-frame
errors are left out (they stay in the experiments' own results.json).
"""
import json
import os
import sys


def collect(label, path):
    with open(path, encoding="utf-8") as f:
        results = json.load(f)
    folds = []
    for fold in results["folds"]:
        runs = [{key: run.get(key) for key in ("clip", "camera", "method", "ok", "frames",
                                               "mean_mm", "decomposition")}
                for run in fold["runs"] if run["method"] == "mht"]
        folds.append({"person": fold["person"], "seed": fold["seed"],
                      "training_persons": fold["training_persons"],
                      "summary": fold["summary"].get("mht"), "runs": runs})
    return {"label": label, "command": results["command"],
            "provenance": results.get("provenance", {}), "protocol": results["protocol"],
            "pooled": results["pooled"].get("mht"), "folds": folds}


def main():
    if len(sys.argv) < 3 or any("=" not in a for a in sys.argv[2:]):
        print(__doc__, file=sys.stderr)
        return 2
    out = sys.argv[1]
    experiments = [collect(*arg.split("=", 1)) for arg in sys.argv[2:]]
    tmp = out + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump({"training_persons": experiments}, f, indent=1, sort_keys=True)
        f.write("\n")
    os.replace(tmp, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
