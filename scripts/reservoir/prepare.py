"""Validate the reservoir input table (or load the Poseidon wells) into the dataset table.

Errors name the file, row and column; with ``drop_bad_rows: true`` bad rows, short wells and
constant attributes are dropped and listed in the dataset's JSON description.
"""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_table, write_json, write_table
from ipsw9.reservoir.data import dataset_schema, load_poseidon, prepare_dataset


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--table", required=True, help="attribute table (.parquet or .csv)")
    ap.add_argument("--dataset", required=True, help="dataset table (.parquet)")
    ap.add_argument("--meta", required=True, help="dataset description (.json)")
    ap.add_argument("--synthetic", action="store_true", help="input made by the generator")
    args = ap.parse_args(argv)
    log = configure_logging()
    p = args.params
    if p["input_format"] == "poseidon":
        pos = p["poseidon"]
        raw = load_poseidon(args.table, resample_ms=pos["resample_ms"],
                            attributes=pos["attributes"], target=pos["target"])
        target, well_col, time_col = pos["target"], "well", "time_ms"
        features = None
    else:
        raw = read_table(args.table)
        target, well_col, time_col = p["target"], p["well_column"], p["time_column"]
        features = p["features"]
    ds = prepare_dataset(raw, source=args.table, target=target, well_column=well_col,
                         time_column=time_col, features=features,
                         coordinates=p["coordinates"] or None,
                         min_samples_per_well=p["min_samples_per_well"],
                         drop_bad_rows=p["drop_bad_rows"])
    log.info("dataset: %d wells, %d samples, target %s, attributes %s",
             ds.table["well"].nunique(), len(ds.table), target, ds.features)
    write_table(ds.table, args.dataset, dataset_schema(ds.features, ds.has_coordinates))
    counts = ds.table.groupby("well").size()
    write_json({
        "source": args.table, "synthetic": bool(args.synthetic),
        "input_format": p["input_format"], "target": target,
        "features": ds.features, "coordinates": ds.has_coordinates,
        "n_wells": int(counts.size), "n_samples": len(ds.table),
        "samples_per_well": {str(k): int(v) for k, v in counts.items()},
        "target_std": float(ds.table["target"].std(ddof=1)),
        "dropped": ds.dropped,
    }, args.meta)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
