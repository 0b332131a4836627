# One sample of the emulated R30A angular transducer channel, as the DAQ sees it.
#
# The R30A is an AC-excited RVDT (rotary variable differential transformer)
# measuring the wing roll angle. Its demodulated output is linear in angle over
# about +-30 deg (+-0.52 rad) and sine-like over a full turn. The signal
# conditioner forms the ratiometric output (output_voltage / excitation_voltage)
# to reject excitation drift and converts it to an angle.
# Units are SI, angles in radians; roll is positive right wing down (REP 103,
# rotation about the body x axis pointing forward).

# Status value: output within the linear range, angle valid.
uint8 STATUS_OK=0
# Status value: |angle| beyond the linear range (about +-30 deg); the angle is
# computed from the sine-like characteristic and is less accurate.
uint8 STATUS_OUT_OF_LINEAR_RANGE=1
# Status value: the ADC is at a rail (min or max code); angle and roll_rate are
# not valid.
uint8 STATUS_SATURATED=2

# Acquisition time of the sample (DAQ clock) and frame of the transducer.
std_msgs/Header header

# Demodulated transducer output voltage, V.
float64 output_voltage

# RMS excitation voltage applied to the transducer primary, as the conditioner
# measures it: the low-pass filtered reference it divides the output by, V.
float64 excitation_voltage

# Raw ADC count of the demodulated output (signed, two's complement), counts.
int32 adc_code

# Conditioned roll angle from the ratiometric output, rad.
float64 angle

# Roll rate derived by the conditioner (filtered derivative of angle), rad/s.
float64 roll_rate

# Channel status, one of the STATUS_* constants above.
uint8 status
