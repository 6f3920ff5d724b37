# Public datasets named in the config (e.g. seismic.image: f3_inline362) are fetched into
# data.raw_dir before the chapter's first rule: from the local mirror when it holds them, else
# downloaded; every file's SHA-256 is checked against data/sources.yaml.


for _dataset in sorted(
    {ds.name: ds for ds in DATASETS_USED.values()}.values(), key=lambda ds: ds.name
):

    rule:
        """Fetch one public dataset of data/sources.yaml (mirror first, checksum verified)."""
        name:
            f"fetch_{_dataset.name}"
        output:
            [os.path.join(config["data"]["raw_dir"], _dataset.name, f.name) for f in _dataset.files],
        log:
            log_path("data", f"fetch_{_dataset.name}"),
        benchmark:
            bench_path("data", f"fetch_{_dataset.name}")
        retries: 2
        localrule: True
        resources:
            mem_mb=200,
        params:
            run=step("data/fetch.py"),
            dataset=_dataset.name,
            raw_dir=config["data"]["raw_dir"],
        shell:
            '{params.run} --sources "$IPSW9_ROOT"/data/sources.yaml --dataset {params.dataset}'
            " --raw-dir {params.raw_dir:q} > {log} 2>&1"
