#!/usr/bin/env python3
"""Floating-point operations executed, from a callgrind profile taken with --dump-instr=yes.

Each executed x86 instruction of the profiled binary is classified by its mnemonic (objdump -d):
SSE/AVX arithmetic on floats counts its lanes (addss 1, addps 4, addsd 1, addpd 2, vfmadd*ps 8
per 4 lanes...), comparisons, conversions, moves and shuffles count 0. Instructions in shared
libraries (libm's expf, atan2f, sincosf...) are not disassembled here; their calls are listed
instead. Usage: tools/flop_count.py CALLGRIND_OUT BINARY   (docs/egocentric-coordinates.md "Cost")
"""
import re
import subprocess
import sys
from collections import Counter

ARITH = re.compile(r'^v?(add|sub|mul|div|sqrt|min|max|rcp|rsqrt|hadd|hsub|addsub|dp)(ss|ps|sd|pd)$')
FMA = re.compile(r'^vf(n?m)(add|sub|addsub|subadd)(132|213|231)(ss|ps|sd|pd)$')
LANES = {'ss': 1, 'sd': 1, 'ps': 4, 'pd': 2}


def mnemonics(binary):
    """address -> (mnemonic, operands) of every instruction of `binary`."""
    out = subprocess.run(['objdump', '-d', '--no-show-raw-insn', binary], capture_output=True,
                         text=True, check=True).stdout
    table = {}
    for line in out.splitlines():
        m = re.match(r'^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$', line)
        if m:
            table[int(m.group(1), 16)] = (m.group(2), m.group(3))
    return table


def flops_of(mnemonic, operands):
    m = ARITH.match(mnemonic)
    if m:
        lanes = LANES[m.group(2)]
        if m.group(2) in ('ps', 'pd') and '%ymm' in operands:
            lanes *= 2
        return lanes
    m = FMA.match(mnemonic)
    if m:
        lanes = LANES[m.group(4)] * (2 if '%ymm' in operands else 1)
        return 2 * lanes
    return 0


def main():
    profile, binary = sys.argv[1], sys.argv[2]
    table = mnemonics(binary)
    counts, calls = count_self(profile, binary.split('/')[-1])
    total = Counter()
    unknown = 0
    for address, n in counts.items():
        entry = table.get(address)
        if entry is None:
            unknown += n
            continue
        f = flops_of(*entry)
        if f:
            total[entry[0]] += f * n
    flops = sum(total.values())
    print(f'flops {flops}')
    for mnemonic, f in total.most_common(12):
        print(f'  {mnemonic:12s} {f}')
    print(f'instructions not found in the disassembly: {unknown}')
    libm = {k: v for k, v in calls.items() if re.search(r'(exp|log|sin|cos|tan|pow)', k)}
    for name, n in sorted(libm.items(), key=lambda kv: -kv[1])[:12]:
        print(f'  calls {name}: {n}')


def count_self(profile, binary_name):
    """Self cost per instruction address (call cost lines, which follow calls=, excluded)."""
    counts = Counter()
    calls_to = Counter()
    names = {}
    positions = ['line']
    last = {}
    in_binary = False
    cfn = None
    after_calls = False
    with open(profile) as f:
        for raw in f:
            line = raw.rstrip('\n')
            if line.startswith('positions:'):
                positions = line.split()[1:]
                continue
            m = re.match(r'^(c?ob|c?fn|c?fl|fi|fe)=\((\d+)\)(?: (.*))?$', line)
            if m:
                kind, ident, name = m.groups()
                base = kind[1:] if kind.startswith('c') and kind != 'c' else kind
                if base in ('fi', 'fe'):
                    base = 'fl'
                if name is not None:
                    names[(base, ident)] = name
                name = names.get((base, ident), '')
                if kind == 'ob':
                    in_binary = name.endswith('/' + binary_name)
                elif kind == 'cfn':
                    cfn = name
                continue
            if line.startswith('calls='):
                after_calls = True
                if in_binary and cfn:
                    calls_to[cfn] += int(line.split('=')[1].split()[0])
                continue
            if not line or not (line[0].isdigit() or line[0] in '+-*'):
                continue
            parts = line.split()
            values = []
            for i, p in enumerate(parts[:len(positions)]):
                key = positions[i]
                if p == '*':
                    v = last.get(key, 0)
                elif p[0] in '+-':
                    v = last.get(key, 0) + int(p, 0)
                else:
                    v = int(p, 0)
                last[key] = v
                values.append(v)
            if after_calls:
                after_calls = False
                continue
            if in_binary and len(parts) > len(positions):
                counts[values[0]] += int(parts[len(positions)])
    return counts, calls_to


if __name__ == '__main__':
    main()
