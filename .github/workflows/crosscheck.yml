# The cross-check spread over a matrix of shards, then one report (crosscheck run --shard K/N, crosscheck merge).
# Each shard job writes a complete report of its own and succeeds once that report is written; the merge job joins
# them (it refuses shards of different commits, knobs, modes, candidates or drivers) and its exit code is the
# verdict: 0 every scene passed, 1 a verdict failed, 2 a scene could not be judged.
# tests/test_ci_example.py runs the shard and merge steps' scripts locally (N = 2, one stage): keep the commands in
# `run:` scripts that read only the environment variables below.
name: crosscheck

on:
  push:
  pull_request:

env:
  PY: .venv/bin/python
  # Which scenes (empty: the whole library), e.g. "--stage lines --stage triangles".
  CROSSCHECK_SELECTION: ""

jobs:
  shard:
    runs-on: ubuntu-latest
    container: debian:12  # scripts/setup.sh installs what it needs on Debian 12
    strategy:
      fail-fast: false
      matrix:
        shard: [1, 2, 3]
    env:
      CI_NODE_INDEX: ${{ matrix.shard }}
      CI_NODE_TOTAL: ${{ strategy.job-total }}
    steps:
      - uses: actions/checkout@v4
      - name: set up
        run: bash scripts/setup.sh
      - name: cross-check one shard
        run: |
          $PY -m crosscheck run $CROSSCHECK_SELECTION --shard "$CI_NODE_INDEX/$CI_NODE_TOTAL" \
            --out "reports/shard-$CI_NODE_INDEX" \
            || test -f "reports/shard-$CI_NODE_INDEX/results.json"
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: shard-${{ matrix.shard }}
          path: reports/shard-${{ matrix.shard }}

  merge:
    needs: shard
    if: always()
    runs-on: ubuntu-latest
    container: debian:12
    steps:
      - uses: actions/checkout@v4
      - name: set up
        run: bash scripts/setup.sh
      - uses: actions/download-artifact@v4
        with:
          pattern: shard-*
          path: reports
      - name: merge the shards
        run: |
          $PY -m crosscheck merge reports/shard-* --out reports/out --junit reports/out/junit.xml
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: crosscheck-report
          path: reports/out
