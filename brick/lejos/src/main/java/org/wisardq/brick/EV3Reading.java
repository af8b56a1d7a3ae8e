package org.wisardq.brick;

/** One EV3 reading (paper section V): ultrasonic distance in cm (255 = no echo) and the two front touch sensors. */
public final class EV3Reading {
    public final double distanceCm;
    public final boolean touchLeft;
    public final boolean touchRight;

    public EV3Reading(double distanceCm, boolean touchLeft, boolean touchRight) {
        this.distanceCm = distanceCm;
        this.touchLeft = touchLeft;
        this.touchRight = touchRight;
    }

    @Override
    public String toString() {
        return "[" + distanceCm + ", " + touchLeft + ", " + touchRight + "]";
    }
}
