#!/usr/bin/env bash
# A throw-away PostgreSQL server for the tuning tests (and for trying `sb3-hier tune --storage postgresql://...`).
#
#   .ci/postgres.sh start [DIR]   initdb into DIR (default $SB3_HIER_PG_DIR or /tmp/sb3_hier_pg), start the server on
#                                 127.0.0.1 with a free port, create the database, print its URL (also written to DIR/url)
#   .ci/postgres.sh stop [DIR]    stop that server and delete DIR
#   .ci/postgres.sh url [DIR]     print the URL of a running server
#
# Exit status 3: no PostgreSQL binaries (initdb/pg_ctl) on this machine -- install them with
# `apt-get install -y postgresql`; the tests then skip with that message. Trust authentication, localhost only:
# for tests, never for a shared server. As root the server runs as the `postgres` user (initdb refuses root).
set -euo pipefail

cmd="${1:-}"
dir="${2:-${SB3_HIER_PG_DIR:-/tmp/sb3_hier_pg}}"
db="sb3hier_test"
user="sb3hier"

find_bin() {
    if command -v pg_ctl >/dev/null 2>&1 && command -v initdb >/dev/null 2>&1; then
        dirname "$(readlink -f "$(command -v pg_ctl)")"
        return 0
    fi
    local best=""
    for d in /usr/lib/postgresql/*/bin /usr/local/pgsql/bin /opt/homebrew/bin; do
        if [ -x "$d/pg_ctl" ] && [ -x "$d/initdb" ]; then best="$d"; fi
    done
    [ -n "$best" ] && echo "$best"
}

as_owner() {
    # run "$@" as the server's owner (the postgres user when we are root)
    if [ "$(id -u)" = "0" ]; then
        local owner="postgres"
        id "$owner" >/dev/null 2>&1 || owner="nobody"
        if command -v runuser >/dev/null 2>&1; then
            runuser -u "$owner" -- "$@"
        else
            su -s /bin/sh "$owner" -c "$(printf '%q ' "$@")"
        fi
    else
        "$@"
    fi
}

case "$cmd" in
start)
    bin="$(find_bin || true)"
    if [ -z "$bin" ]; then
        echo "postgres.sh: no PostgreSQL server binaries (initdb, pg_ctl) found in PATH or /usr/lib/postgresql/*/bin;" \
            "install them with: apt-get install -y postgresql" >&2
        exit 3
    fi
    if [ -f "$dir/url" ] && as_owner "$bin/pg_ctl" -D "$dir/data" status >/dev/null 2>&1; then
        cat "$dir/url"
        exit 0
    fi
    rm -rf "$dir"
    mkdir -p "$dir"
    if [ "$(id -u)" = "0" ]; then
        owner="postgres"
        id "$owner" >/dev/null 2>&1 || owner="nobody"
        chown "$owner" "$dir"
    fi
    port="$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')"
    as_owner "$bin/initdb" -D "$dir/data" -U "$user" --auth=trust -E UTF8 >"$dir/initdb.log" 2>&1 || {
        cat "$dir/initdb.log" >&2
        exit 1
    }
    as_owner "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 60 \
        -o "-c listen_addresses=127.0.0.1 -p $port -c unix_socket_directories=$dir -c max_connections=100 -c fsync=off" \
        start >/dev/null || {
        cat "$dir/server.log" >&2
        exit 1
    }
    as_owner "$bin/createdb" -h 127.0.0.1 -p "$port" -U "$user" "$db"
    url="postgresql://$user@127.0.0.1:$port/$db"
    echo "$url" >"$dir/url"
    echo "$url"
    ;;
stop)
    bin="$(find_bin || true)"
    if [ -n "$bin" ] && [ -d "$dir/data" ]; then
        as_owner "$bin/pg_ctl" -D "$dir/data" -m fast -w stop >/dev/null 2>&1 || true
    fi
    rm -rf "$dir"
    ;;
url)
    cat "$dir/url"
    ;;
*)
    echo "usage: $0 start|stop|url [DIR]" >&2
    exit 2
    ;;
esac
