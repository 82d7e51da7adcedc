"""Reads every model `smpc simulate --record-models DIR` recorded with HiGHS's own MPS reader
(highspy), solves it to optimality and checks the optimum against the recorded one.

    python scripts/mps_check.py DIR

Exits non-zero when a file does not read, or an optimum differs from the one recorded for a
model the run solved to optimality (with a relative gap of 0)."""
import json
import pathlib
import sys
from importlib.metadata import version

import highspy


def main(folder: str) -> int:
    root = pathlib.Path(folder)
    entries = [json.loads(l) for l in (root / "index.jsonl").read_text().splitlines() if l.strip()]
    checked, failures = 0, []
    for e in entries:
        h = highspy.Highs()
        h.setOptionValue("output_flag", False)
        h.setOptionValue("mip_rel_gap", 0.0)
        h.setOptionValue("threads", 1)
        if h.readModel(str(root / e["file"])) != highspy.HighsStatus.kOk:
            failures.append(f"{e['file']}: HiGHS could not read it")
            continue
        lp = h.getLp()
        if (lp.num_col_, lp.num_row_) != (e["columns"], e["rows"]):
            failures.append(f"{e['file']}: {lp.num_col_} columns, {lp.num_row_} rows read, {e['columns']}, {e['rows']} recorded")
            continue
        if e["status"] != "optimal" or e["mip_rel_gap"] != 0 or e["objective"] is None:
            continue
        h.run()
        if h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
            failures.append(f"{e['file']}: {h.modelStatusToString(h.getModelStatus())}")
            continue
        z, want = h.getInfo().objective_function_value, e["objective"]
        # HiGHS stops at an absolute gap of 1e-6 (its default) even at relative gap 0, and the
        # linearised tie-break's costs are of that order: 1e-5 relative tells a model that
        # reads back different (an E row read as L moved an optimum from 4.74 to 0) from two
        # runs' tolerances
        if abs(z - want) > 1e-5 * (1 + abs(want)):
            failures.append(f"{e['file']}: optimum {z}, recorded {want}")
        checked += 1
    print(f"mps_check {folder}: {len(entries)} files read by HiGHS's own reader (highspy {version('highspy')}), {checked} optima compared, {len(failures)} failures")
    for f in failures[:20]:
        print("  " + f)
    return 1 if failures or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
