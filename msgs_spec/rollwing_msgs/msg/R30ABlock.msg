# A block of consecutive samples of the emulated R30A channel, as a data-acquisition driver
# publishes its buffer: the fields of R30AChannel (see there for their meaning and units) as
# arrays of equal length, one element per sample.
#
# The twin publishes blocks on /r30a/block instead of per-sample /r30a when it runs faster than
# real time (sim node parameter r30a_stream: auto, samples or blocks), so that the same data take
# fewer messages. Sample k of a block was acquired at header.stamp + k * sample_period (to the
# nanosecond: the stamps of per-sample /r30a are each sample's instant rounded to the ns).

# Acquisition time of the first sample (DAQ clock) and frame of the transducer.
std_msgs/Header header

# Time between consecutive samples, s (1 / the R30A sample rate).
float64 sample_period

# Per sample, as in R30AChannel: demodulated transducer output voltage, V.
float64[] output_voltage

# Per sample: RMS excitation voltage as the conditioner measures it, V.
float64[] excitation_voltage

# Per sample: raw ADC count of the demodulated output, counts.
int32[] adc_code

# Per sample: conditioned roll angle, rad (REP 103: positive right wing down).
float64[] angle

# Per sample: roll rate derived by the conditioner, rad/s (REP 103).
float64[] roll_rate

# Per sample: channel status, one of R30AChannel's STATUS_* constants.
uint8[] status
