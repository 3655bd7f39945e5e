"""Design studies over many designs of one base spec: sweeps, failure probabilities,
sensitivities and sizing by optimization, from one study file (issue 21).

On top of the pipeline and under the command line (cvtsize/layers.py): a study writes its
values into the base spec's data at spec paths, runs each design through the stages (the
vectorized engine study/batch.py when it is there and the study is static, else the
per-design evaluator study/evaluate.py) and hands its result (results.SweepResult,
results.SizeResult) to the one output layer, as every command does.

Modules
-------
model.py     the study file's structure and JSON Schema (`cvtsize schema --study`)
load.py      study file → Study, every error at its line
paths.py     spec paths: the numeric field, its unit and physical range
sampling.py  the designs: grid, lhs, sobol (Saltelli), montecarlo
headline.py  the headline results of a design
evaluate.py  the per-design evaluator (and the reference of the vectorized engine)
batch.py     the vectorized engine: the static stages over N designs at once (override arrays
             by dotted path → per check id value/limit/passed[N], the headline results, the
             designs that break a spec rule)
batch_paths.py  the engine's dotted paths: resolved on the validated base spec, applied as arrays
validity.py  the spec's rules (field ranges, cross-field rules) over a batch of designs
engine.py    which evaluator runs a chunk of designs
runner.py    chunks of designs on local processes or a Dask cluster, rows as they come
rows.py      result rows: the journal, CSV and parquet
stats.py     failure probabilities (Wilson), sensitivities (Spearman, Sobol'), margins, Pareto
sweep.py     `cvtsize sweep`: the study's SweepResult
size.py      `cvtsize size`: the optimum, its binding checks
sized.py     the sized spec: the base spec's text with the sized values, and its check
"""
