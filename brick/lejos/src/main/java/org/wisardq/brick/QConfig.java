package org.wisardq.brick;

/**
 * Q-learning parameters (wisardq.rl.qlearning.QConfig); immutable.
 *
 * <p>Epsilon is the paper's constant unless {@link #epsilonEnd} is set: then it is annealed
 * linearly from {@link #epsilon} to {@link #epsilonEnd} over the learner's first
 * {@link #epsilonCycles} actions and stays there (conformance/README.md section 5).
 */
public final strictfp class QConfig {
    public final double alpha;
    public final double gamma;
    public final double epsilon;
    public final int nActions;
    public final int maxStates;
    /** Unsigned 64-bit seed. */
    public final long seed;
    /** The end of the epsilon schedule; null = no schedule (the paper's constant epsilon). */
    public final Double epsilonEnd;
    /** Length of the anneal in actions: > 0 with a schedule, 0 without. */
    public final long epsilonCycles;

    public QConfig(double alpha, double gamma, double epsilon, int nActions, int maxStates, long seed) {
        this(alpha, gamma, epsilon, nActions, maxStates, seed, null, 0);
    }

    public QConfig(double alpha, double gamma, double epsilon, int nActions, int maxStates, long seed,
            Double epsilonEnd, long epsilonCycles) {
        check("alpha", alpha);
        check("gamma", gamma);
        check("epsilon", epsilon);
        if (nActions < 1) {
            throw new IllegalArgumentException("n_actions must be a positive integer, got " + nActions);
        }
        if (maxStates < 1) {
            throw new IllegalArgumentException("max_states must be a positive integer, got " + maxStates);
        }
        if (epsilonEnd != null) {
            check("epsilon_end", epsilonEnd);
        }
        if (epsilonCycles < 0) {
            throw new IllegalArgumentException("epsilon_cycles must be an integer >= 0, got " + epsilonCycles);
        }
        if ((epsilonEnd == null) != (epsilonCycles == 0)) {
            throw new IllegalArgumentException("an epsilon schedule needs both epsilon_end and epsilon_cycles > 0 (got "
                    + "epsilon_end=" + epsilonEnd + ", epsilon_cycles=" + epsilonCycles + ")");
        }
        this.alpha = alpha;
        this.gamma = gamma;
        this.epsilon = epsilon;
        this.nActions = nActions;
        this.maxStates = maxStates;
        this.seed = seed;
        this.epsilonEnd = epsilonEnd;
        this.epsilonCycles = epsilonCycles;
    }

    private static void check(String name, double v) {
        if (!(v >= 0.0 && v <= 1.0)) {
            throw new IllegalArgumentException(name + " must be a number in [0, 1], got " + v);
        }
    }

    /** True when epsilon is annealed (the knowledge file then carries qlearning.steps). */
    public boolean scheduled() {
        return epsilonEnd != null;
    }

    /** The exploration rate of action number {@code steps} (0-based) of the learner's life. */
    public double epsilonAt(long steps) {
        return epsilonAt(epsilon, epsilonEnd == null ? epsilon : epsilonEnd, epsilonCycles, steps);
    }

    /** end + (start - end) * (1 - steps / cycles), three IEEE operations in this order; constant outside the anneal. */
    public static double epsilonAt(double epsilon, double epsilonEnd, long epsilonCycles, long steps) {
        if (epsilonCycles <= 0) {
            return epsilon;
        }
        if (steps >= epsilonCycles) {
            return epsilonEnd;
        }
        return epsilonEnd + (epsilon - epsilonEnd) * (1.0 - (double) steps / (double) epsilonCycles);
    }

    public QConfig withSeed(long newSeed) {
        return new QConfig(alpha, gamma, epsilon, nActions, maxStates, newSeed, epsilonEnd, epsilonCycles);
    }

    public boolean sameSettings(QConfig o) {
        return Double.compare(alpha, o.alpha) == 0 && Double.compare(gamma, o.gamma) == 0
                && Double.compare(epsilon, o.epsilon) == 0 && nActions == o.nActions && maxStates == o.maxStates
                && (epsilonEnd == null ? o.epsilonEnd == null
                        : o.epsilonEnd != null && Double.compare(epsilonEnd, o.epsilonEnd) == 0)
                && epsilonCycles == o.epsilonCycles;
    }
}
