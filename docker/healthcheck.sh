#!/bin/bash
# The container's health check: GET /healthz on the port granmixd listens on
# (GRANMIXD_PORT, 8080 by default), with bash's /dev/tcp, so that the image
# needs no HTTP client.  Exit 0 when the answer is 200, 1 otherwise.
exec 3<>"/dev/tcp/127.0.0.1/${GRANMIXD_PORT:-8080}" || exit 1
printf 'GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n' >&3
IFS= read -r -t 3 status <&3 || exit 1
case "$status" in
"HTTP/1.1 200 "*) exit 0 ;;
*) exit 1 ;;
esac
