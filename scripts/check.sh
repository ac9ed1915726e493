#!/usr/bin/env bash
# What CI runs, locally, fastest first. Run as yourself: packages are installed only when missing
# and only as root (CI); otherwise the script says which are missing and goes on.
exec bash "$(dirname "$0")/../.ci/run"
