# The regression on several machines: the lint gate and the tests that need no simulator
# in one fast job; the whole regression (make test) split into SHARDS pytest-split shards
# by tests/durations.json, each uploading its builds' functional coverage databases; then
# one job merging every shard's coverage, failing on a bin no shard hit, as make test does
# on one machine. scripts/ci_local.py runs these jobs here as they are written;
# tests/test_ci_workflow.py checks the file.
name: ci

on:
  push:
  pull_request:

env:
  SHARDS: "2"
  # the Blender comparisons must run, not skip (tanspace/mesh/blender.py)
  TS_REQUIRE_BLENDER: "1"

jobs:
  fast:
    runs-on: ubuntu-24.04
    container: debian:bookworm
    steps:
      - uses: actions/checkout@v4
      - name: bootstrap
        run: apt-get update -qq && apt-get install -y -qq make git && make bootstrap
      - name: lint
        run: make lint
      - name: tests without a simulator
        run: .venv/bin/python -m pytest -n 2 -m "not sim" tests

  shard:
    runs-on: ubuntu-24.04
    container: debian:bookworm
    strategy:
      fail-fast: false
      matrix:
        group: [1, 2]
    steps:
      - uses: actions/checkout@v4
      - name: bootstrap
        run: apt-get update -qq && apt-get install -y -qq make git && make bootstrap
      - name: shard
        run: make test SPLITS=$SHARDS GROUP=${{ matrix.group }}
      - name: coverage databases
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: coverage-${{ matrix.group }}
          path: |
            build/sim/*/funcov.json
            build/sim/*/funcov.xml

  coverage:
    needs: shard
    runs-on: ubuntu-24.04
    container: debian:bookworm
    steps:
      - uses: actions/checkout@v4
      - uses: actions/download-artifact@v4
        with:
          pattern: coverage-*
          path: shards
      - name: bootstrap
        run: apt-get update -qq && apt-get install -y -qq make git && make bootstrap
      - name: merge
        run: .venv/bin/tanspace coverage-merge shards/*
