-- wrk script for the reverse-proxy failover test (tests/scripts/test_nginx.sh):
-- POSTs the file GM_WRK_BODY as JSON and, when done, prints one JSON line
-- with the requests, every kind of failure wrk counts, and the latency
-- percentiles (ms) — the test parses it.
local f = assert(io.open(os.getenv("GM_WRK_BODY") or "example.json", "rb"))
wrk.method = "POST"
wrk.body = f:read("*a")
f:close()
wrk.headers["Content-Type"] = "application/json"

function done(summary, latency, requests)
    local e = summary.errors
    io.write(string.format(
        '{"requests":%d,"duration_s":%.3f,"connect":%d,"read":%d,"write":%d,"status":%d,"timeout":%d,' ..
        '"p50_ms":%.3f,"p99_ms":%.3f,"max_ms":%.3f}\n',
        summary.requests, summary.duration / 1e6, e.connect, e.read, e.write, e.status, e.timeout,
        latency:percentile(50) / 1e3, latency:percentile(99) / 1e3, latency.max / 1e3))
end
