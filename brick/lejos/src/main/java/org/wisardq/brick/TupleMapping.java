package org.wisardq.brick;

/**
 * The tuple mapping (conformance/README.md section 3): N = ceil(L / n) RAMs of n input positions,
 * a permutation of the L inputs completed with below(L) draws when n does not divide L.
 */
public final class TupleMapping {
    public static final int MAX_TUPLE_SIZE = 16;

    private TupleMapping() {}

    public static int rams(int inputBits, int tupleSize) {
        return (inputBits + tupleSize - 1) / tupleSize;
    }

    public static int[][] make(int inputBits, int tupleSize, SplitMix64 rng) {
        if (inputBits < 1) {
            throw new IllegalArgumentException("input_bits must be a positive integer, got " + inputBits);
        }
        if (tupleSize < 1 || tupleSize > MAX_TUPLE_SIZE) {
            throw new IllegalArgumentException("tuple_size must be an integer in [1, " + MAX_TUPLE_SIZE + "], got " + tupleSize);
        }
        int n = rams(inputBits, tupleSize);
        int[] flat = new int[n * tupleSize];
        int[] perm = rng.permutation(inputBits);
        System.arraycopy(perm, 0, flat, 0, inputBits);
        for (int i = inputBits; i < flat.length; i++) {
            flat[i] = rng.belowInt(inputBits);
        }
        int[][] mapping = new int[n][tupleSize];
        for (int j = 0; j < n; j++) {
            System.arraycopy(flat, j * tupleSize, mapping[j], 0, tupleSize);
        }
        return mapping;
    }

    /** out[j] = sum over k of bits[mapping[j][k]] * 2^k. */
    public static void addresses(int[][] mapping, byte[] bits, int[] out) {
        for (int j = 0; j < mapping.length; j++) {
            int a = 0;
            int[] row = mapping[j];
            for (int k = 0; k < row.length; k++) {
                if (bits[row[k]] != 0) {
                    a |= 1 << k;
                }
            }
            out[j] = a;
        }
    }
}
