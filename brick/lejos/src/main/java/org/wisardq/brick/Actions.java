package org.wisardq.brick;

/** Action ids, in this order everywhere (Q-table columns, knowledge files, the sim protocol). */
public final class Actions {
    public static final int FORWARD = 0;
    public static final int SPIN_LEFT = 1;
    public static final int SPIN_RIGHT = 2;
    public static final String[] NAMES = {"forward", "spin_left", "spin_right"};

    private Actions() {}
}
