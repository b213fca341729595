#!/usr/bin/env python3
"""Looks in a crosscut binary for a failed store-to-load forwarding the compiler wrote.

g++ 12 sometimes builds a 3-vector temporary (an Eigen cross product, say) in a stack slot
with 8-byte stores and reads it back with one 16-byte load. The load cannot be forwarded
from two stores: it waits for both to reach the cache, a stall of some 10 to 20 cycles,
every time round the loop. In FlushPairBlock it took half of that loop's time in the smoke
lifting cylinder (docs/performance.md, "Store-to-load forwarding").

The check is a heuristic on the disassembly: an 8-byte store (movsd, movlpd, movhpd, movq)
to OFF(%rsp), then within 40 instructions a 16-byte load or packed operation reading
OFF(%rsp) or OFF-8(%rsp), with no call between them (a spill around a call, such as
the slow path of sqrt, costs the call, not the stall). It lists the functions with such a pair, most first; hot loops
(the contact gathers and flushes, the effects' Compute) should not be among them; set-up
code may be, harmlessly.

  python3 bench/store-forwarding.py build/client/crosscut [NAME-SUBSTRING]   # default dem::
Exit status 1 when a function whose name contains Gather, Flush, ::Compute or
FinishForces has one (those are the per-contact and per-particle loops).
"""
import collections
import re
import subprocess
import sys


def main():
    if len(sys.argv) < 2:
        print(__doc__.strip().splitlines()[0], file=sys.stderr)
        print("usage: store-forwarding.py BINARY [NAME-SUBSTRING]", file=sys.stderr)
        return 2
    binary = sys.argv[1]
    wanted = sys.argv[2] if len(sys.argv) > 2 else "dem::"
    disassembly = subprocess.run(["objdump", "-d", "--no-show-raw-insn", "-C", binary],
                                 capture_output=True, text=True, check=True).stdout
    store8 = re.compile(r"\s(movsd|movlpd|movhpd|movq)\s+%xmm\d+,(-?0x[0-9a-f]+|)\(%rsp\)")
    load16 = re.compile(r"\s(movupd|movapd|movups|movaps|addpd|subpd|mulpd|divpd|maxpd|minpd|"
                        r"andpd|xorpd|unpcklpd)\s+(-?0x[0-9a-f]+|)\(%rsp\),%xmm")
    function = None
    recent = collections.deque(maxlen=40)  # offsets of recent 8-byte stores (None: other)
    found = collections.defaultdict(list)
    for line in disassembly.splitlines():
        header = re.match(r"^[0-9a-f]+ <(.*)>:$", line)
        if header:
            function = header.group(1)
            recent.clear()
            continue
        if function is None or wanted not in function:
            continue
        if "\tcall " in line or " call " in line:
            recent.clear()  # a spill around a call: the call costs far more than the stall
            continue
        store = store8.search(line)
        if store:
            recent.append(int(store.group(2) or "0", 16))
            continue
        load = load16.search(line)
        if load:
            offset = int(load.group(2) or "0", 16)
            if offset in recent or offset + 8 in recent:
                found[function].append(line.split(":")[0].strip())
        recent.append(None)
    hot = re.compile(r"Gather|Flush|::Compute\(|FinishForces")
    status = 0
    for function, addresses in sorted(found.items(), key=lambda kv: -len(kv[1])):
        is_hot = bool(hot.search(function))
        status |= is_hot
        print(f"{len(addresses):3d}  {'HOT ' if is_hot else '    '}{function[:120]}  at {' '.join(addresses[:4])}")
    if not found:
        print("no 8-byte store read back by a 16-byte load within 40 instructions")
    return 1 if status else 0


if __name__ == "__main__":
    sys.exit(main())
