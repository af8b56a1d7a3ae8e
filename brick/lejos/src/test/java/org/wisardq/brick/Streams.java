package org.wisardq.brick;

import java.io.ByteArrayOutputStream;
import java.io.IOException;
import java.io.InputStream;

/** What the integration tests read from a process or a jar entry, whole (Java 7 has no readAllBytes). */
final class Streams {
    private Streams() {}

    /** Every byte of {@code in}, which is closed afterwards. */
    static byte[] readAll(InputStream in) throws IOException {
        try (InputStream i = in) {
            ByteArrayOutputStream b = new ByteArrayOutputStream();
            byte[] buf = new byte[8192];
            int n;
            while ((n = i.read(buf)) > 0) {
                b.write(buf, 0, n);
            }
            return b.toByteArray();
        }
    }
}
