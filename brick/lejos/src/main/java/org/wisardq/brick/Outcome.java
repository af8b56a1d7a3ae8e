package org.wisardq.brick;

/** What an action did: hit = a blocked forward move. */
public final class Outcome {
    public final boolean hit;
    public final double movedM;

    public Outcome(boolean hit, double movedM) {
        this.hit = hit;
        this.movedM = movedM;
    }
}
