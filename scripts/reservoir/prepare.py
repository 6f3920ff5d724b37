"""Validate the reservoir input table (or load the Poseidon wells) into the dataset table.

Errors name the file, row and column; with ``on_invalid: drop`` bad rows, short wells and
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
    ap.add_argument("--input", required=True, help="attribute table (.parquet or .csv)")
    ap.add_argument("--out", required=True, help="dataset table (.parquet)")
    ap.add_argument("--meta", required=True, help="dataset description (.json)")
    ap.add_argument("--synthetic", action="store_true", help="input made by the generator")
    args = ap.parse_args(argv)
    log = configure_logging()
    p = args.params
    if p.get("input_format", "table") == "poseidon":
        pos = p.get("poseidon", {})
        raw = load_poseidon(args.input, resample_ms=pos.get("resample_ms", 4.0),
                            attributes=pos.get("attributes", ["integrated_near",
                                                              "integrated_mid",
                                                              "integrated_far",
                                                              "envelope_mid", "bg_vel"]),
                            target=pos.get("target", "vp"))
        target, well_col, time_col = pos.get("target", "vp"), "well", "time_ms"
        features = None
    else:
        raw = read_table(args.input)
        target, well_col, time_col = p["target"], p["well_column"], p["time_column"]
        features = p.get("features")
    ds = prepare_dataset(raw, source=args.input, target=target, well_column=well_col,
                         time_column=time_col, features=features,
                         coordinates=p.get("coordinates") or None,
                         min_samples_per_well=p.get("min_samples_per_well", 10),
                         on_invalid=p.get("on_invalid", "error"))
    log.info("dataset: %d wells, %d samples, target %s, attributes %s",
             ds.table["well"].nunique(), len(ds.table), target, ds.features)
    write_table(ds.table, args.out, dataset_schema(ds.features, ds.has_coordinates))
    counts = ds.table.groupby("well").size()
    write_json({
        "source": args.input, "synthetic": bool(args.synthetic),
        "input_format": p.get("input_format", "table"), "target": target,
        "features": ds.features, "coordinates": ds.has_coordinates,
        "n_wells": int(counts.size), "n_samples": len(ds.table),
        "samples_per_well": {str(k): int(v) for k, v in counts.items()},
        "target_std": float(ds.table["target"].std(ddof=1)),
        "dropped": ds.dropped,
    }, args.meta)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
