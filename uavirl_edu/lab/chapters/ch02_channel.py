"""Chapter 2's exercises: the channel of section 2.1, eqs. (1)-(6)."""

from __future__ import annotations

from ...sim.channel import los_probability, path_loss_db, snr_per_rb, throughput_bps
from ..checker import Exercise, close, register

register(Exercise(
    key="02-los-probability",
    title="eq. (3), the LoS probability, as a function of the elevation angle",
    reference=lambda elevation_deg, c1, c2: float(los_probability(elevation_deg, c1, c2)),
    cases=[(10.0, 9.61, 0.16), (45.0, 9.61, 0.16), (90.0, 9.61, 0.16), (30.0, 12.08, 0.11)],
    hidden_cases=[(60.0, 9.61, 0.16), (5.0, 12.08, 0.11)],
    compare=close(rtol=1e-6),
    hint="eq. (3) is a logistic curve in the elevation angle, taken in degrees (not radians); "
         "reread where C1 and C2 enter it: at 90 degrees the probability is close to 1",
))

register(Exercise(
    key="02-average-path-loss",
    title="eq. (4), the average path loss, from eqs. (1)-(3)",
    reference=lambda height_m, horizontal_m, frequency_hz, c1, c2, eta_los_db, eta_nlos_db:
        float(path_loss_db(height_m, horizontal_m, frequency_hz, c1, c2, eta_los_db,
                           eta_nlos_db)),
    cases=[(50.0, 0.0, 2e9, 12.076, 0.114, 1.6, 23.0),
           (50.0, 17.320508, 2e9, 12.076, 0.114, 1.6, 23.0),
           (20.0, 60.0, 2e9, 27.23, 0.08, 2.3, 34.0),
           (150.0, 5.0, 2.4e9, 9.61, 0.16, 1.0, 20.0),
           (10.0, 200.0, 3.5e9, 4.88, 0.43, 0.1, 21.0)],
    compare=close(rtol=1e-6),
    hint="eqs. (1)-(2) use the 3-D distance between the UAV and the BS, eq. (3) the elevation "
         "angle in degrees, and eq. (4) weighs the LoS and NLoS losses by their probabilities "
         "(in dB); check the straight-above case d = 0",
))

register(Exercise(
    key="02-throughput",
    title="eqs. (5)-(6), the UAV's uplink throughput for a power and a channel gain",
    reference=lambda power_mw, gain, noise_dbm, n_resource_blocks, rb_bandwidth_hz:
        float(throughput_bps(snr_per_rb(power_mw, gain, noise_dbm, n_resource_blocks),
                             rb_bandwidth_hz, n_resource_blocks)),
    cases=[(50.0, 3.9e-6, -90.0, 4, 180e3), (200.0, 3.9e-6, -90.0, 4, 180e3),
           (110.0, 1e-9, -90.0, 4, 180e3), (80.0, 2e-7, -100.0, 1, 1e6),
           (140.0, 5e-8, -90.0, 8, 180e3)],
    hidden_cases=[(120.0, 1e-7, -95.0, 2, 360e3)],
    compare=close(rtol=1e-6),
    hint="the power is split evenly over the K resource blocks and the noise N0 (dBm) is that "
         "of one block, so convert it to mW before eq. (5); eq. (6) adds up the Shannon rate of "
         "every block, in bit/s",
))
