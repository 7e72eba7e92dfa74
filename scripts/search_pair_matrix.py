#!/usr/bin/env python3
"""The matrix M of paprsek's paired low-discrepancy draws (renderer/sampling/sampler.h).

A pair draws Sobol' dimensions 0 and 1 at the shuffled index s (first half) and at M s
(second half). M is upper triangular with a unit diagonal, so each half is a (0,2)-sequence;
this greedy search picks M column by column, each time the candidate (of TRIES random ones)
that gives the 4D digital net (dims 0, 1 at s; dims 0, 1 at M s) of 2^(k+1) points the
smallest t-value. Prints the t-values and the columns as sampler.cpp's kPairColumns
(bit-reversed: bit p of column j is output index bit p).

    python3 scripts/search_pair_matrix.py 12 16 300   # seed, columns searched, tries: paprsek's M
"""
import random
import sys
B=32
def van(): return [1<<(B-1-k) for k in range(B)]
def pascal():
    # column j: digit i (0-based) = binom(j,i) mod 2 -> python bit B-1-i
    return [sum(1<<(B-1-i) for i in range(B) if (i & j)==i) for j in range(B)]
def row(cols,r,m):
    v=0
    for k in range(m):
        if (cols[k]>>(B-1-r))&1: v|=1<<k
    return v
def indep(vecs):
    basis={}
    for v in vecs:
        while v:
            h=v.bit_length()-1
            if h in basis: v^=basis[h]
            else: basis[h]=v; break
        if not v: return False
    return True
def net_ok(mats,m,t):
    s=len(mats)
    rows=[[row(M,r,m) for r in range(m)] for M in mats]
    def rec(i,left,acc):
        if i==s-1:
            return indep(acc+rows[i][:left])
        for d in range(left+1):
            if not rec(i+1,left-d,acc+rows[i][:d]): return False
        return True
    return rec(0,m-t,[])
def tval(mats,m,tmax=None):
    for t in range(0,m+1):
        if tmax is not None and t>tmax: return t
        if net_ok(mats,m,t): return t
    return m
def compose(C,M):
    out=[]
    for k in range(B):
        col=M[k]; v=0
        for j in range(B):
            if (col>>(B-1-j))&1: v^=C[j]
        out.append(v)
    return out
C0=van(); C1=pascal()
random.seed(int(sys.argv[1]) if len(sys.argv)>1 else 1)
MMAX=int(sys.argv[2]) if len(sys.argv)>2 else 14
M=[]
ts=[]
for k in range(B):
    best=None
    tries = int(sys.argv[3]) if k < MMAX else 1
    for _ in range(tries):
        v=1<<(B-1-k)
        for j in range(k):
            if random.random()<0.5: v|=1<<(B-1-j)
        cand=M+[v]
        if k<MMAX:
            X=compose(C0,cand+[0]*(B-k-1)); Y=compose(C1,cand+[0]*(B-k-1))
            lim = best[0] if best else None
            t=tval([C0,C1,X,Y],k+1,lim)
            if best is None or t<best[0]: best=(t,v)
            if t<= (0 if k<1 else 1 if k<3 else 2 if k<7 else 3): break
        else:
            best=(None,v)
    M.append(best[1]); ts.append(best[0])
    print(k+1,best[0],file=sys.stderr,flush=True)
# reversed words: bit p set iff python bit B-1-p
def rev(v): return sum(1<<p for p in range(B) if (v>>(B-1-p))&1)
print("t-values",ts)
print(",".join("0x%08xu"%rev(c) for c in M))
