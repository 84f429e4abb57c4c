# pre-commit (https://pre-commit.com): `pip install pre-commit && pre-commit install`.
# Local hooks that install their tool from PyPI; the rules are in pyproject.toml, the same
# that `bash scripts/lint.sh` applies.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        language: python
        additional_dependencies: ["ruff==0.17.7"]
        entry: ruff check --force-exclude
        types_or: [python, pyi]
      - id: ruff-format
        name: ruff format
        language: python
        additional_dependencies: ["ruff==0.17.7"]
        entry: ruff format --force-exclude --check
        types_or: [python, pyi]
        # Manual until the tree has been formatted once (`pre-commit run --hook-stage manual`).
        stages: [manual]
      - id: fortitude
        name: fortitude check
        language: python
        additional_dependencies: ["fortitude-lint==0.10.0"]
        entry: fortitude check
        files: '\.(f90|F90)$'
