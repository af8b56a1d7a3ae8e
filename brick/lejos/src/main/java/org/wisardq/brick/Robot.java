package org.wisardq.brick;

import java.io.Closeable;
import java.io.IOException;

/** The one seam between the Figure 7 loop and a body (the brick's motors, or a robot served by wisardq). */
public interface Robot extends Closeable {
    EV3Reading sense() throws IOException;

    Outcome act(int action) throws IOException;

    /** True once the user asked to stop (ESCAPE on the brick); the loop ends after the current cycle. */
    boolean stopRequested();

    /** Stops the motors and releases the body; safe to call more than once. */
    @Override
    void close() throws IOException;
}
