# pre-commit hook for design repositories:
#   repos:
#     - repo: <this repository>
#       rev: <a tag or commit>
#       hooks:
#         - id: linkage-check
#           files: ^mechanisms/      # where your mechanism files live
- id: linkage-check
  name: linkage check (mechanism files assemble and meet their expect blocks)
  entry: linkage check
  language: python
  files: \.(yaml|yml)$
  types: [yaml]
  pass_filenames: true
  require_serial: false
