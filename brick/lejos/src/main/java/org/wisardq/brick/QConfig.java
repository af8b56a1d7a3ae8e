package org.wisardq.brick;

/** Q-learning parameters (wisardq.rl.qlearning.QConfig); immutable. */
public final strictfp class QConfig {
    public final double alpha;
    public final double gamma;
    public final double epsilon;
    public final int nActions;
    public final int maxStates;
    /** Unsigned 64-bit seed. */
    public final long seed;

    public QConfig(double alpha, double gamma, double epsilon, int nActions, int maxStates, long seed) {
        check("alpha", alpha);
        check("gamma", gamma);
        check("epsilon", epsilon);
        if (nActions < 1) {
            throw new IllegalArgumentException("n_actions must be a positive integer, got " + nActions);
        }
        if (maxStates < 1) {
            throw new IllegalArgumentException("max_states must be a positive integer, got " + maxStates);
        }
        this.alpha = alpha;
        this.gamma = gamma;
        this.epsilon = epsilon;
        this.nActions = nActions;
        this.maxStates = maxStates;
        this.seed = seed;
    }

    private static void check(String name, double v) {
        if (!(v >= 0.0 && v <= 1.0)) {
            throw new IllegalArgumentException(name + " must be a number in [0, 1], got " + v);
        }
    }

    public QConfig withSeed(long newSeed) {
        return new QConfig(alpha, gamma, epsilon, nActions, maxStates, newSeed);
    }

    public boolean sameSettings(QConfig o) {
        return Double.compare(alpha, o.alpha) == 0 && Double.compare(gamma, o.gamma) == 0
                && Double.compare(epsilon, o.epsilon) == 0 && nActions == o.nActions && maxStates == o.maxStates;
    }
}
