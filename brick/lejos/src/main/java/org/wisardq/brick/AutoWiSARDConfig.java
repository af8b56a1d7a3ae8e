package org.wisardq.brick;

/** Everything that defines an AutoWiSARD (wisardq.wnn.autowisard.AutoWiSARDConfig); immutable. */
public final strictfp class AutoWiSARDConfig {
    public final int inputBits;
    public final int tupleSize;
    public final double wMin;
    public final double wMax;
    /** null = infinity ("always train inside the window"). */
    public final Double theta;
    public final boolean partial;
    public final int maxClasses;
    /** Unsigned 64-bit seed. */
    public final long seed;

    public AutoWiSARDConfig(int inputBits, int tupleSize, double wMin, double wMax, Double theta, boolean partial,
                            int maxClasses, long seed) {
        if (inputBits < 1) {
            throw new IllegalArgumentException("input_bits must be a positive integer, got " + inputBits);
        }
        if (tupleSize < 1 || tupleSize > TupleMapping.MAX_TUPLE_SIZE) {
            throw new IllegalArgumentException("tuple_size must be an integer in [1, " + TupleMapping.MAX_TUPLE_SIZE
                    + "] (dense 2**n RAMs), got " + tupleSize);
        }
        checkFraction("w_min", wMin);
        checkFraction("w_max", wMax);
        this.inputBits = inputBits;
        this.tupleSize = tupleSize;
        this.wMin = wMin;
        this.wMax = wMax;
        this.theta = theta;
        this.partial = partial;
        this.maxClasses = maxClasses;
        this.seed = seed;
        int lo = wMinCount(), hi = wMaxCount();
        if (!(lo < hi)) {
            throw new IllegalArgumentException("the learning window needs W_min < W_max as RAM counts; w_min=" + wMin
                    + " -> " + lo + ", w_max=" + wMax + " -> " + hi + " of N=" + rams() + " RAMs");
        }
        if (hi < 1) {
            throw new IllegalArgumentException("w_max=" + wMax + " gives W_max=0 of N=" + rams() + " RAMs: nothing could be learned");
        }
        if (theta != null && !(theta > 0 && !Double.isInfinite(theta))) {
            throw new IllegalArgumentException("theta must be a positive number or null (always train), got " + theta);
        }
        if (maxClasses < 1) {
            throw new IllegalArgumentException("max_classes must be a positive integer, got " + maxClasses);
        }
    }

    private static void checkFraction(String name, double v) {
        if (!(v >= 0.0 && v <= 1.0)) {
            throw new IllegalArgumentException(name + " must be a fraction of the RAM count in [0, 1], got " + v);
        }
    }

    /** A window edge as a RAM count: floor(f * N + 0.5). */
    public static int windowCount(double fraction, int rams) {
        return (int) Math.floor(fraction * rams + 0.5);
    }

    public int rams() {
        return TupleMapping.rams(inputBits, tupleSize);
    }

    public int wMinCount() {
        return windowCount(wMin, rams());
    }

    public int wMaxCount() {
        return windowCount(wMax, rams());
    }

    public double thetaValue() {
        return theta == null ? Double.POSITIVE_INFINITY : theta;
    }

    public AutoWiSARDConfig withSeed(long newSeed) {
        return new AutoWiSARDConfig(inputBits, tupleSize, wMin, wMax, theta, partial, maxClasses, newSeed);
    }

    /** Same settings, seed aside. */
    public boolean sameSettings(AutoWiSARDConfig o) {
        return inputBits == o.inputBits && tupleSize == o.tupleSize && Double.compare(wMin, o.wMin) == 0
                && Double.compare(wMax, o.wMax) == 0 && (theta == null ? o.theta == null : theta.equals(o.theta))
                && partial == o.partial && maxClasses == o.maxClasses;
    }
}
