// texsketch: 32-bit integer hashing, bit for bit the NumPy mirror
// texsketch/stylization/_hash.py.
//
// OSL's `int` is a signed 32-bit integer: multiplication wraps modulo 2^32 (two's
// complement), xor is bitwise, but `>>` shifts arithmetically (it copies the sign bit).
// lowbias32 needs the *logical* shift of an unsigned 32-bit value, so every right shift
// is masked: ushr(x, k) = (x >> k) & ((1 << (32 - k)) - 1) clears the k copied sign bits.
// Negative lattice coordinates and seeds are the same bit patterns as NumPy's
// as_u32() (two's complement), so no conversion is needed.
#ifndef TEXSKETCH_HASH_H
#define TEXSKETCH_HASH_H

int ts_ushr(int x, int k) { return (x >> k) & ((1 << (32 - k)) - 1); }

int lowbias32(int v)
{
    int x = v;
    x = x ^ ts_ushr(x, 16);
    x = x * 0x7feb352d;
    x = x ^ ts_ushr(x, 15);
    x = x * 0x846ca68b;
    x = x ^ ts_ushr(x, 16);
    return x;
}

// hash of the lattice point (i, j) = (column, row) under seed
int hash2(int i, int j, int seed)
{
    int h = lowbias32(seed);
    h = lowbias32(h ^ j);
    return lowbias32(h ^ i);
}

int hash3(int i, int j, int k, int seed) { return lowbias32(hash2(i, j, seed) ^ k); }

// uint32 hash -> [0, 1): the top 24 bits times 2^-24 (exact in float)
float to_unit(int h) { return (float)ts_ushr(h, 8) * (1.0 / 16777216.0); }

// the hash's top bit (bit 31), as NumPy's `h >> 31` on uint32
int top_bit(int h) { return ts_ushr(h, 31); }

#endif
