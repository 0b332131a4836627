# A reader's progress on the twin's R30A stream (/r30a or /r30a/block): credit-based flow control.
#
# A reader that asks for lossless delivery (the recorder, the sweep controller) publishes one on
# /flow/credit as it takes samples, and at least every few tenths of a second while it waits. The
# twin keeps at most its flow_window of sim time of samples published ahead of the slowest such
# reader, so it runs as fast as that reader takes it; with no reader asking, it is not held back.

# stamp: the acquisition time of the newest R30A sample the reader has taken (zero: none yet).
std_msgs/Header header

# The reader's node name; the twin follows each reader by it.
string reader

# True when the reader stops taking samples: the twin no longer waits for it.
bool final
