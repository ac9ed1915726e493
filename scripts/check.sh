#!/usr/bin/env bash
# What CI runs, locally, fastest first.
exec bash "$(dirname "$0")/../.ci/run"
