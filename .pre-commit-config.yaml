# ruff, ruff-format and mypy from the project's own environment (pip install -e ".[dev]"), so the
# hooks check with the same versions as .ci/run and need no download of their own
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff
        entry: ruff check --fix
        language: system
        types: [python]
        files: ^src/
      - id: ruff-format
        name: ruff-format
        entry: ruff format
        language: system
        types: [python]
        files: ^src/
      - id: mypy
        name: mypy
        entry: mypy
        language: system
        types: [python]
        files: ^(src|benchmarks)/
        pass_filenames: false
