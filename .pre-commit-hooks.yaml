# pre-commit (https://pre-commit.com) hooks for repositories that keep cvtsize specs.
# Use in .pre-commit-config.yaml:
#   - repo: <this repository's URL>
#     rev: <a tag>
#     hooks:
#       - id: cvtsize-check
# The hooks look at every YAML file and check those that declare themselves cvtsize specs
# (the yaml-language-server schema modeline naming cvtsize, or a top-level `layout:` key):
# `cvtsize init`'s cvtsize.yaml, specs/*.yaml, a spec anywhere. Other YAML is skipped. One
# run gets all the files (require_serial) and prints the summary: the verdict and the
# failures only (-q); `cvtsize check SPEC` shows the rest.
- id: cvtsize-check
  name: cvtsize check
  description: Run the cvtsize design checks on changed spec files (exit 1 on a failed check, 2 on a bad spec).
  entry: cvtsize check --quiet --only-specs
  language: python
  types: [yaml]
  require_serial: true
- id: cvtsize-check-strict
  name: cvtsize check --strict
  description: As cvtsize-check, and fail on model-validity warnings too (waive accepted ones in the spec's waive:).
  entry: cvtsize check --quiet --only-specs --strict
  language: python
  types: [yaml]
  require_serial: true
