package org.flexarm.bench;

import org.flexarm.Scenario;
import org.flexarm.ScenarioLoader;
import org.flexarm.Simulator;
import org.flexarm.Summary;
import org.flexarm.Trace;

import java.util.Arrays;
import java.util.Locale;

/**
 * Warm-loop timing of the embedded benchmark: 20 runs to warm the JIT, then 50 timed runs; prints
 * the median wall time of one full 24,000-step run (integration and trace recording).
 *
 * <pre>java -cp java/target/flexarm.jar org.flexarm.bench.Benchmark [WARMUP [RUNS]]</pre>
 */
public final class Benchmark {
    private Benchmark() {
    }

    public static void main(String[] args) {
        int warmup = args.length > 0 ? Integer.parseInt(args[0]) : 20;
        int runs = args.length > 1 ? Integer.parseInt(args[1]) : 50;
        Scenario scenario = ScenarioLoader.benchmark();

        double checksum = 0.0;
        for (int i = 0; i < warmup; i++) {
            checksum += Simulator.simulate(scenario).summary().rmsError();
        }
        double[] ms = new double[runs];
        Trace last = null;
        for (int i = 0; i < runs; i++) {
            long t0 = System.nanoTime();
            last = Simulator.simulate(scenario);
            ms[i] = (System.nanoTime() - t0) / 1e6;
            checksum += last.size();
        }
        Arrays.sort(ms);
        double median = runs % 2 == 1 ? ms[runs / 2] : 0.5 * (ms[runs / 2 - 1] + ms[runs / 2]);
        Summary s = last.summary();
        System.out.println(String.format(Locale.ROOT,
                "flexarm java benchmark: %d steps, median %.3f ms per run (min %.3f, max %.3f; %d warm-up, %d timed runs)",
                s.steps(), median, ms[0], ms[runs - 1], warmup, runs));
        System.out.println(String.format(Locale.ROOT,
                "rms_error %.6f  J_hat_final %.6f  b_hat_final %.6f  (checksum %.3f)",
                s.rmsError(), s.jHatFinal(), s.bHatFinal(), checksum));
    }
}
