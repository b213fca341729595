#!/usr/bin/env python3
"""Writes the RPC target's seed inputs (corpus/rpc/seed-*): call sequences a client and a
worker make, each call a method byte (its place among the Sweeps, Workers and Loop
methods of proto/crosscut.proto), a length byte and the request in protobuf's wire
format, written here by hand so that no protobuf module is needed."""
import os
import struct

METHODS = ["SubmitSweep", "GetSweep", "ListSweeps", "CancelSweep", "WatchSweep",
           "GetExtraction", "GetBias", "GetDelimitation", "ListJobs",
           "LeaseJob", "Heartbeat", "ReportResult", "ReturnLease",
           "ImportMeasurements", "ListMeasurementSets", "GetMeasurementSet",
           "SaveModelVersion", "ListModelVersions", "GetModelVersion",
           "RecordComparison", "GetComparison", "ListComparisons"]


def varint(n):
    out = b""
    while True:
        byte = n & 0x7F
        n >>= 7
        if n:
            out += bytes([byte | 0x80])
        else:
            return out + bytes([byte])


def field_varint(number, value):
    return varint(number << 3) + varint(value)


def field_bytes(number, value):
    if isinstance(value, str):
        value = value.encode()
    return varint(number << 3 | 2) + varint(len(value)) + value


def field_double(number, value):
    return varint(number << 3 | 1) + struct.pack("<d", value)


def call(method, request=b""):
    assert len(request) < 256, method
    return bytes([METHODS.index(method), len(request)]) + request


def report(job, token, lot_mass):
    delimitation = field_double(1, 0.1) + field_double(2, 0.09) + field_varint(3, 9) + \
        field_varint(4, 10) + field_varint(5, 1)
    group = field_double(1, 15.0) + field_double(3, lot_mass) + field_varint(4, 100) + \
        field_double(5, lot_mass / 10) + field_varint(6, 10) + field_bytes(8, delimitation)
    result = field_bytes(1, group) + field_bytes(4, "test")
    return field_varint(1, job) + field_bytes(2, token) + field_bytes(5, result)


seeds = {
    "submit-lease-report": call("SubmitSweep", field_bytes(1, "scenario: sphere_drop\nreplicates: 2\n"))
    + call("LeaseJob", field_bytes(1, "w:1:0"))
    + call("ReportResult", report(1, "1-0000000000000000", 3.0))
    + call("GetSweep", field_varint(1, 1)),
    "submit-watch-jobs": call("SubmitSweep", field_bytes(1, "scenario: cutter\nscale: smoke\n"))
    + call("ListSweeps") + call("WatchSweep", field_varint(1, 1)) + call("ListJobs", field_varint(1, 1)),
    "lease-beat-return": call("LeaseJob", field_bytes(1, "w"))
    + call("Heartbeat", field_varint(1, 1) + field_bytes(2, "1-abc") + field_double(3, 0.5))
    + call("ReturnLease", field_varint(1, 1) + field_bytes(2, "1-abc") + field_bytes(3, "stop")),
    "tables-cancel": call("GetExtraction", field_varint(1, 1)) + call("GetBias", field_varint(1, 1))
    + call("GetDelimitation", field_varint(1, 1)) + call("CancelSweep", field_varint(1, 1)),
    "measurements": call("ImportMeasurements", field_bytes(1, "m") + field_bytes(4,
        field_varint(1, 2) + field_bytes(2, "sphere_drop") + field_bytes(4, "restitution")
        + field_double(5, 0.3) + field_double(6, 0.01) + field_varint(7, 3) + field_bytes(8, "-")))
    + call("ListMeasurementSets") + call("GetMeasurementSet", field_bytes(1, "m")),
    "models": call("SaveModelVersion", field_bytes(1, "v2") + field_bytes(2, "")
                   + field_bytes(3, "paper") + field_bytes(4, "a note"))
    + call("ListModelVersions") + call("GetModelVersion", field_bytes(1, "paper")),
    "comparisons": call("RecordComparison", field_bytes(1, "paper") + field_bytes(2, "m"))
    + call("GetComparison", field_varint(1, 1)) + call("ListComparisons"),
}
here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "rpc")
os.makedirs(here, exist_ok=True)
for name, data in seeds.items():
    with open(os.path.join(here, "seed-" + name), "wb") as f:
        f.write(data)
print(f"make_rpc_seeds.py: {len(seeds)} seeds in {here}")
