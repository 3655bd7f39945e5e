# pre-commit (https://pre-commit.com) hooks for repositories that keep cvtsize specs.
# Use in .pre-commit-config.yaml:
#   - repo: <this repository's URL>
#     rev: <a tag>
#     hooks:
#       - id: cvtsize-check
# The hooks get the commit's YAML and CSV files and check (--only-specs):
#   * the YAML files that declare themselves cvtsize specs: the yaml-language-server schema
#     modeline naming cvtsize (what `cvtsize init` writes), the comment `# cvtsize-spec`, or a
#     top-level `layout: pto|scvt` — any other YAML (a Jekyll _config.yml, a CI workflow) is
#     skipped;
#   * the specs that read a changed CSV (a valve FRF, a drive cycle), found among
#     [tool.cvtsize] specs in pyproject.toml, else under the repository's top folder.
# A commit with none of these passes (nothing to check). One run gets all the files
# (require_serial) and prints the summary: the verdict and the failures only (-q);
# `cvtsize check SPEC` shows the rest.
- id: cvtsize-check
  name: cvtsize check
  description: Run the cvtsize design checks on changed specs and on the specs that read a changed data file (exit 1 on a failed check, 2 on a bad spec).
  entry: cvtsize check --quiet --only-specs
  language: python
  types_or: [yaml, csv]
  require_serial: true
- id: cvtsize-check-strict
  name: cvtsize check --strict
  description: As cvtsize-check, and fail on model-validity warnings too (waive accepted ones in the spec's waive:).
  entry: cvtsize check --quiet --only-specs --strict
  language: python
  types_or: [yaml, csv]
  require_serial: true
