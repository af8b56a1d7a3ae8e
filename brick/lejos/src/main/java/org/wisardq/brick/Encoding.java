package org.wisardq.brick;

/**
 * Sensor readings to the paper's 30-bit patterns (6x5, row-major: bit {@code row * 5 + col}).
 *
 * <p>Table 4 (ev3): X = ultrasonic under the threshold (30 cm), Y = not X, L / R = front-left /
 * front-right touch pressed. NaN, negative and far distances (255 = no echo, +Infinity) are not X.
 * Table 1 (sonar13): 13 ranges, each cell {@code S <= t} or {@code S > t}; NaN or negative = no echo.
 */
public final strictfp class Encoding {
    public static final int ROWS = 6;
    public static final int COLS = 5;
    public static final int PATTERN_BITS = ROWS * COLS;
    /** The paper's EV3 rule (section V): "an obstacle is less than 30 cm". */
    public static final double EV3_OBSTACLE_CM = 30.0;
    /** What the EV3 ultrasonic reports when it hears no echo. */
    public static final double NO_ECHO_CM = 255.0;

    /** Table 4 verbatim. */
    static final String[] TABLE4 = {"LLL00", "L00XX", "LX0XR", "XX00R", "0YRRR", "YYYYY"};

    /** Table 1: sensor index per cell (-1 = fixed 0) and whether the cell is "S <= t". */
    private static final int[] T1_SENSOR = {
        5, 0, 6, 7, 12,
        4, 1, -1, 8, 11,
        3, 2, -1, 9, 10,
        2, 3, -1, 10, 9,
        1, 4, -1, 11, 8,
        0, 5, 6, 12, 7,
    };
    private static final boolean[] T1_LE = {
        true, false, true, true, false,
        true, false, false, true, false,
        true, false, false, true, false,
        true, false, false, true, false,
        true, false, false, true, false,
        true, false, false, true, false,
    };

    private Encoding() {}

    /** Ultrasonic says "obstacle" strictly under the threshold; NaN and negative never do. */
    public static boolean ev3Obstacle(double distanceCm, double obstacleCm) {
        return distanceCm >= 0.0 && distanceCm < obstacleCm;
    }

    public static byte[] ev3(double distanceCm, boolean touchLeft, boolean touchRight, double obstacleCm) {
        boolean x = ev3Obstacle(distanceCm, obstacleCm);
        byte[] out = new byte[PATTERN_BITS];
        int i = 0;
        for (String row : TABLE4) {
            for (int c = 0; c < COLS; c++, i++) {
                char ch = row.charAt(c);
                boolean v = ch == 'L' ? touchLeft : ch == 'R' ? touchRight : ch == 'X' ? x : ch == 'Y' && !x;
                out[i] = (byte) (v ? 1 : 0);
            }
        }
        return out;
    }

    public static byte[] ev3(EV3Reading r, double obstacleCm) {
        return ev3(r.distanceCm, r.touchLeft, r.touchRight, obstacleCm);
    }

    public static byte[] sonar13(double[] ranges, double threshold) {
        if (ranges.length != 13) {
            throw new IllegalArgumentException("sonar13 needs 13 ranges S0..S12, got " + ranges.length);
        }
        byte[] out = new byte[PATTERN_BITS];
        for (int i = 0; i < PATTERN_BITS; i++) {
            int s = T1_SENSOR[i];
            if (s < 0) {
                continue;
            }
            double d = ranges[s];
            boolean near = d <= threshold && d >= 0.0;
            out[i] = (byte) (near == T1_LE[i] ? 1 : 0);
        }
        return out;
    }

    /** "0101..." to bits; anything but 0 and 1, or the wrong length, is refused. */
    public static byte[] parseBits(String text, int length) {
        if (text.length() != length) {
            throw new IllegalArgumentException("a pattern of " + length + " bits, got " + text.length() + " characters");
        }
        byte[] out = new byte[length];
        for (int i = 0; i < length; i++) {
            char ch = text.charAt(i);
            if (ch != '0' && ch != '1') {
                throw new IllegalArgumentException("a pattern of 0 and 1, got " + Json.quote(text));
            }
            out[i] = (byte) (ch - '0');
        }
        return out;
    }

    public static String bitsToString(byte[] bits) {
        StringBuilder sb = new StringBuilder(bits.length);
        for (byte b : bits) {
            sb.append(b != 0 ? '1' : '0');
        }
        return sb.toString();
    }
}
