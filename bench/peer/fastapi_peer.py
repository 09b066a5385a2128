#!/usr/bin/python3
"""The benchmark's peer served: the same model (granmix_peer.py: numpy and
scipy) behind FastAPI and uvicorn, as a Python team would serve it.

    python3 bench/peer/fastapi_peer.py PORT

POST /v1/msd takes a granmix /v1/msd request (times as a list) and answers
the response-shaped JSON of granmix_peer.as_response; GET /healthz answers
{"status":"ok"} (the served floor).  One uvicorn worker: the peer of one
granmixd on the same machine (bench/served.sh)."""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import granmix_peer as gp  # noqa: E402
import uvicorn  # noqa: E402
from fastapi import FastAPI, Request  # noqa: E402
from fastapi.responses import Response  # noqa: E402

app = FastAPI()


@app.get("/healthz")
def healthz():
    return Response(b'{"status":"ok"}\n', media_type="application/json")


@app.post("/v1/msd")
async def msd(request: Request):
    req = json.loads(await request.body())
    out = gp.compute(req, req.get("tolerance", 1e-10))
    body = json.dumps(gp.as_response(req, out)).encode() + b"\n"
    return Response(body, media_type="application/json")


if __name__ == "__main__":
    uvicorn.run(app, host="127.0.0.1", port=int(sys.argv[1]), log_level="warning",
                access_log=False)
