"""The paper's experiments, one module per figure group; :mod:`.reproduce` runs them all.

Each module has ``run(seeds, out) -> Result``: it runs its experiment for every seed through the
batched kernel, saves its figures into ``out`` and returns the rows of the report table.
"""
