# pre-commit (https://pre-commit.com) hooks for repositories that keep cvtsize specs.
# Use in .pre-commit-config.yaml:
#   - repo: <this repository's URL>
#     rev: <a tag>
#     hooks:
#       - id: cvtsize-check
#         files: ^specs/.*\.ya?ml$     # where your specs live
- id: cvtsize-check
  name: cvtsize check
  description: Run the cvtsize design checks on changed spec files (exit 1 on a failed check, 2 on a bad spec).
  entry: cvtsize check
  language: python
  types: [yaml]
  files: (^|/)specs/.*\.ya?ml$
  require_serial: false
- id: cvtsize-check-strict
  name: cvtsize check --strict
  description: As cvtsize-check, and fail on model-validity warnings too.
  entry: cvtsize check --strict
  language: python
  types: [yaml]
  files: (^|/)specs/.*\.ya?ml$
