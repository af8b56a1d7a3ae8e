package org.wisardq.brick;

/**
 * Rewards for the four outcomes of a cycle (Tables 2 and 5) and the reward rule.
 *
 * <p>A spin is "same" when there was no spin yet or the previous spin had the same direction
 * (however many forward moves came between); a forward move leaves the remembered spin alone.
 */
public final strictfp class RewardTable {
    public static final int NO_SPIN = -1;

    public final double hit;
    public final double forward;
    public final double spinSame;
    public final double spinOpposite;

    /** Table 2 (simulation). */
    public static final RewardTable TABLE2_SIM = new RewardTable(-0.7, 1.0, -0.1, -0.3);
    /** Table 5 (EV3), read in Table 2's row order. */
    public static final RewardTable TABLE5_EV3 = new RewardTable(-3.0, 3.0, 0.5, 0.05);

    public RewardTable(double hit, double forward, double spinSame, double spinOpposite) {
        for (double v : new double[] {hit, forward, spinSame, spinOpposite}) {
            if (Double.isNaN(v) || Double.isInfinite(v)) {
                throw new IllegalArgumentException("rewards must be finite numbers, got " + v);
            }
        }
        this.hit = hit;
        this.forward = forward;
        this.spinSame = spinSame;
        this.spinOpposite = spinOpposite;
    }

    public double reward(int action, int lastSpin, boolean hitObstacle) {
        if (action == Actions.FORWARD) {
            return hitObstacle ? hit : forward;
        }
        if (lastSpin == NO_SPIN || lastSpin == action) {
            return spinSame;
        }
        return spinOpposite;
    }

    public static int nextLastSpin(int action, int lastSpin) {
        return action == Actions.SPIN_LEFT || action == Actions.SPIN_RIGHT ? action : lastSpin;
    }

    public boolean sameValues(RewardTable o) {
        return Double.compare(hit, o.hit) == 0 && Double.compare(forward, o.forward) == 0
                && Double.compare(spinSame, o.spinSame) == 0 && Double.compare(spinOpposite, o.spinOpposite) == 0;
    }
}
