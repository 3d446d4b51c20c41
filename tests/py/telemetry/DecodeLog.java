// Decode every event of an LCM log with the generated Java types, the way lcm-spy does: the
// type of each message is found by its fingerprint with lcm-spy's own type database
// (lcm.spy.LCMTypeDatabase, which scans the classpath for LCM types), not by the channel name.
// Prints one line per event, tab-separated:
//   CHANNEL <tab> TYPE <tab> field=value <tab> ...       (arrays as java.util.Arrays prints them)
// and exits 1 on the first event no type decodes.
//
// usage: java -cp lcm.jar:cuffsafe-types.jar:DIR DecodeLog LOG
import java.io.EOFException;
import java.lang.reflect.Field;
import java.lang.reflect.Modifier;
import java.util.Arrays;

import lcm.lcm.LCMDataInputStream;
import lcm.logging.Log;
import lcm.spy.LCMTypeDatabase;

public final class DecodeLog {
    public static void main(String[] args) throws Exception {
        if (args.length != 1) {
            System.err.println("usage: DecodeLog LOG");
            System.exit(2);
        }
        LCMTypeDatabase types = new LCMTypeDatabase();
        Log log = new Log(args[0], "r");
        StringBuilder line = new StringBuilder();
        while (true) {
            Log.Event ev;
            try {
                ev = log.readNext();
            } catch (EOFException end) {
                break;
            }
            long fingerprint = new LCMDataInputStream(ev.data).readLong();
            Class<?> cls = types.getClassByFingerprint(fingerprint);
            if (cls == null) {
                System.err.printf("event %d on %s: no type with fingerprint %016x%n", ev.eventNumber, ev.channel, fingerprint);
                System.exit(1);
            }
            Object msg = cls.getConstructor(byte[].class).newInstance((Object) ev.data);
            line.setLength(0);
            line.append(ev.channel).append('\t').append(cls.getSimpleName());
            for (Field f : cls.getFields()) {
                if (Modifier.isStatic(f.getModifiers())) continue;
                Object v = f.get(msg);
                String s = v instanceof Object[] ? Arrays.deepToString((Object[]) v)
                         : v instanceof double[] ? Arrays.toString((double[]) v)
                         : v instanceof float[] ? Arrays.toString((float[]) v)
                         : v instanceof long[] ? Arrays.toString((long[]) v)
                         : v instanceof short[] ? Arrays.toString((short[]) v)
                         : v instanceof byte[] ? Arrays.toString((byte[]) v)
                         : String.valueOf(v);
                line.append('\t').append(f.getName()).append('=').append(s);
            }
            System.out.println(line);
        }
        log.close();
    }
}
