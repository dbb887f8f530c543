#!/usr/bin/env bash
# A throwaway PostgreSQL 15 for benchmarks and trials (never for a site):
#   scripts/pg-scratch.sh start DIR [PORT]   # prints the DSN of database "locomem"
#   scripts/pg-scratch.sh stop DIR
# initdb + pg_ctl from /usr/lib/postgresql/15/bin (Debian postgresql-15), trust
# authentication on 127.0.0.1 only. PostgreSQL refuses to run as root; as
# root the cluster runs as the system user locomem-test (created if missing).
set -euo pipefail
cmd=${1:-}
dir=${2:-}
port=${3:-55432}
bin=${LOCOMEM_PG_BIN:-/usr/lib/postgresql/15/bin}
if [[ -z "$cmd" || -z "$dir" ]]; then
  sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
as_owner() {
  if [[ $(id -u) -eq 0 ]]; then
    id locomem-test >/dev/null 2>&1 || useradd --system --no-create-home --shell /usr/sbin/nologin locomem-test
    runuser -u locomem-test -- "$@"
  else
    "$@"
  fi
}
case "$cmd" in
  start)
    [[ -x "$bin/initdb" ]] || { echo "no $bin/initdb: apt-get install postgresql-15" >&2; exit 1; }
    mkdir -p "$dir"
    [[ $(id -u) -eq 0 ]] && chown locomem-test "$dir" 2>/dev/null || true
    if [[ ! -d "$dir/data" ]]; then
      as_owner "$bin/initdb" -D "$dir/data" -A trust -U locomem >"$dir/initdb.log"
    fi
    as_owner "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w \
      -o "-p $port -k $dir -c listen_addresses=127.0.0.1 -c max_connections=200" start >/dev/null
    as_owner "$bin/psql" -h 127.0.0.1 -p "$port" -U locomem -d postgres -qAtc \
      "SELECT 1 FROM pg_database WHERE datname = 'locomem'" | grep -q 1 ||
      as_owner "$bin/psql" -h 127.0.0.1 -p "$port" -U locomem -d postgres -qc "CREATE DATABASE locomem"
    echo "host=127.0.0.1 port=$port user=locomem dbname=locomem"
    ;;
  stop)
    as_owner "$bin/pg_ctl" -D "$dir/data" -m fast -w stop >/dev/null
    ;;
  *)
    echo "unknown command '$cmd' (start, stop)" >&2
    exit 2
    ;;
esac
