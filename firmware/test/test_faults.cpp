/**
 * @file test_faults.cpp
 * @brief The bench faults of issue 8 against the fake register map, with the
 * MPU sampling at 1 kHz in 1 ms steps of the fake clock: a bus held low, INT
 * never firing, an MPU reset mid-stream, a stalled loop, a bus that fails
 * mid-stream, commands while set-up fails. (WHO_AM_I 0x70 is in test_streamer.cpp.)
 */

#include <string>
#include <vector>

#include "FakeI2cBus.h"
#include "ImuStreamer.h"
#include "ImuTest.h"
#include "TestSupport.h"

namespace {

/** A board on the bench: streamer, driver with the bus pins, fake chips, a 1 kHz MPU. */
struct Bench {
    FakeI2cBus bus;
    CaptureOutput out;
    ImuMpu9250 imu{bus, &bus};
    ImuStreamer streamer;
    bool intWired = true;
    bool mpuSampling = true;

    explicit Bench(const ImuStreamerSettings& settings = imuStreamerDefaultSettings) : streamer(imu, out, settings) {}

    void begin() { streamer.begin(bus.nowUs); }

    /** One new MPU sample (if data-ready is enabled) and one loop pass, 1 ms later. */
    void step() {
        bus.nowUs += 1000;
        if (mpuSampling && (bus.mpuRegister(0x38) & 0x01)) {
            bus.setDataReady();
            if (intWired) {
                streamer.onDataReady(bus.nowUs);
            }
        }
        streamer.poll(bus.nowUs);
    }

    void run(uint32_t us) {
        const uint32_t end = bus.nowUs + us;
        while (static_cast<int32_t>(bus.nowUs - end) < 0) {
            step();
        }
    }

    std::vector<Frame> frames() const { return parseFrames(out.bytes); }
    std::vector<Frame> samples() const { return framesOfType(frames(), imuFrameTypeSample); }
    std::vector<Frame> infos() const { return framesOfType(frames(), imuFrameTypeInfo); }

    std::vector<std::string> logs() const {
        std::vector<std::string> texts;
        for (const Frame& f : framesOfType(frames(), imuFrameTypeLog)) {
            texts.push_back(std::to_string(f.payload[1]) + " " + std::string(f.payload.begin() + 2, f.payload.end()));
        }
        return texts;
    }

    uint8_t lastStatus() const {
        const std::vector<Frame> i = infos();
        return i.empty() ? 0xFF : i.back().payload[7];
    }

    void send(const std::vector<uint8_t>& payload) {
        for (uint8_t b : commandWire(payload)) {
            streamer.receive(b);
        }
    }

    void clear() { out.bytes.clear(); }
};

bool contains(const std::vector<std::string>& texts, const std::string& text) {
    for (const std::string& t : texts) {
        if (t == text) {
            return true;
        }
    }
    return false;
}

/** Every sample's seq follows the previous one's, and none has OVERRUN. */
bool contiguous(const std::vector<Frame>& samples, size_t from) {
    for (size_t i = from + 1; i < samples.size(); i++) {
        if (u16At(samples[i].payload, 2) != static_cast<uint16_t>(u16At(samples[i - 1].payload, 2) + 1) ||
            (samples[i].payload[1] & imuSampleFlagOverrun)) {
            return false;
        }
    }
    return true;
}

constexpr uint8_t setupShift = imuInfoStatusSetupShift;

}  // namespace

TEST(bus_held_low_at_boot_is_cleared_before_wire_begin) {
    Bench b;
    b.bus.sdaHeldPulses = 4;
    b.begin();
    CHECK(b.bus.log.size() > 2 && b.bus.log[0].kind == 'E' && b.bus.log[1].kind == 'B');
    CHECK_EQ(b.bus.log[1].value, 5u);  // 4 pulses and the STOP's SCL rise happened before Wire.begin()
    CHECK_EQ(b.bus.stopConditions, 1);
    CHECK(contains(b.logs(), "1 I2C bus clear: SDA held low, freed after 4 SCL pulses"));
    CHECK_EQ(b.lastStatus(), imuInfoStatusStreaming | imuInfoStatusMagPresent | imuInfoStatusImuOk |
                                 imuInfoStatusMag16Bit);
    b.clear();
    b.run(10000);
    CHECK_EQ(b.samples().size(), 10u);
    b.clear();
    b.send({0x10});  // a host that opened the port later asks: the warning is repeated
    CHECK(contains(b.logs(), "1 I2C bus clear: SDA held low, freed after 4 SCL pulses"));
}

TEST(bus_held_low_for_good_retries_with_backoff_and_recovers) {
    Bench b;
    b.bus.sdaHeldPulses = -1;
    b.begin();
    CHECK(contains(b.logs(), "2 I2C bus stuck: SDA low after 9 SCL pulses (try 1)"));
    CHECK_EQ(b.lastStatus(), imuInfoStatusStreaming | (1 << setupShift));  // SETUP = BUS_STUCK, no IMU_OK
    CHECK(b.bus.writes().empty());  // nothing is sent on a stuck bus
    CHECK(b.streamer.ledState().setupCode == 1 && !b.streamer.ledState().imuOk);

    // Tries at 0.25, 0.5, 1, 2, 4 and 4 s intervals: record when each bus clear ran.
    std::vector<uint32_t> tries;
    size_t seen = b.bus.log.size();
    const uint32_t t0 = b.bus.nowUs;
    while (tries.size() < 6 && b.bus.nowUs - t0 < 20000000u) {
        b.step();
        for (; seen < b.bus.log.size(); seen++) {
            if (b.bus.log[seen].kind == 'E') {
                tries.push_back(b.bus.nowUs);
            }
        }
    }
    CHECK_EQ(tries.size(), 6u);
    const uint32_t expectedMs[6] = {250, 500, 1000, 2000, 4000, 4000};
    uint32_t previous = t0;
    for (size_t i = 0; i < tries.size() && i < 6; i++) {
        const uint32_t ms = (tries[i] - previous) / 1000;
        CHECK(ms >= expectedMs[i] && ms <= expectedMs[i] + 2);
        previous = tries[i];
    }
    CHECK(contains(b.logs(), "2 I2C bus stuck: SDA low after 9 SCL pulses (try 7)"));
    CHECK(b.samples().empty());

    b.bus.sdaHeldPulses = 2;  // the slave now lets go when clocked
    b.clear();
    b.run(4300000);  // the 8th try comes 4 s after the 7th and takes ~0.1 s
    CHECK(contains(b.logs(), "0 setup OK after 8 tries"));
    CHECK_EQ(b.lastStatus() & 0xE4, imuInfoStatusImuOk);  // SETUP back to 0
    CHECK(b.samples().size() > 10);
    CHECK(b.streamer.ledState().imuOk && b.streamer.ledState().setupCode == 0);
}

TEST(no_mpu_reports_setup_state_and_commands_wait_for_the_chip) {
    Bench b;
    b.bus.mpuPresent = false;
    b.begin();
    CHECK(contains(b.logs(), "2 MPU-9250 not responding at I2C 0x68 (try 1)"));
    CHECK_EQ(b.lastStatus(), imuInfoStatusStreaming | (2 << setupShift));
    b.clear();
    b.send({0x13, 0xC8, 0x00});  // SET_RATE 200 while no chip answers
    const std::vector<Frame> acks = framesOfType(b.frames(), imuFrameTypeAck);
    CHECK(acks.size() == 1 && acks[0].payload[2] == 0 && acks[0].payload[3] == 0);
    CHECK(b.infos().size() == 1 && u16At(b.infos()[0].payload, 12) == 200);
    b.bus.mpuPresent = true;
    b.run(300000);
    CHECK(contains(b.logs(), "0 setup OK after 2 tries"));
    CHECK_EQ(b.bus.mpuRegister(0x19), 4);  // the rate asked for while the chip was away
}

TEST(int_never_firing_falls_back_to_polling_and_counts_the_wait) {
    Bench b;
    b.intWired = false;
    b.begin();
    b.clear();
    b.run(40000);
    const std::vector<std::string> logs = b.logs();
    // Two watchdog looks (each after > 8 ms of silence) that find data but no edge: then polling.
    CHECK(logs.size() == 1 && logs[0] == "1 no INT edge for 18 ms: polling INT_STATUS");
    CHECK(b.lastStatus() & imuInfoStatusIntPolling);
    CHECK(b.streamer.intPolling() && b.streamer.ledState().intPolling);
    const std::vector<Frame> samples = b.samples();
    CHECK(samples.size() >= 20);
    if (samples.size() < 20) {
        return;
    }
    // The samples made before the watchdog's second look are lost, and say so.
    const uint16_t firstSeq = u16At(samples[0].payload, 2);
    CHECK(firstSeq >= 16 && firstSeq <= 18);
    CHECK(samples[0].payload[1] & imuSampleFlagOverrun);
    CHECK(contiguous(samples, 0));
    CHECK_EQ(b.streamer.overruns(), firstSeq);
    // In polling mode t_us is the poll time: one sample per 1 ms step.
    CHECK_EQ(u32At(samples[1].payload, 4) - u32At(samples[0].payload, 4), 1000u);
    b.clear();
    b.send({0x10});
    CHECK(contains(b.logs(), "1 no INT edge: polling INT_STATUS"));
}

TEST(no_int_wire_configured_polls_from_the_start) {
    ImuStreamerSettings settings = imuStreamerDefaultSettings;
    settings.dataReadyInterrupt = false;
    Bench b(settings);
    b.intWired = false;
    b.begin();
    CHECK(b.lastStatus() & imuInfoStatusIntPolling);
    b.clear();
    b.run(20000);
    CHECK(b.logs().empty());
    const std::vector<Frame> samples = b.samples();
    CHECK(samples.size() == 20 && u16At(samples[0].payload, 2) == 0 && contiguous(samples, 0));
}

TEST(mpu_reset_mid_stream_is_detected_and_configuration_reapplied) {
    Bench b;
    b.begin();
    b.send({0x14, 0xF4, 0x01, 8});  // SET_RANGES 500 °/s, 8 g: the re-applied config must be this one
    b.run(100000);
    b.clear();
    b.bus.resetMpu();  // brown-out: every MPU register to its reset value, INT_ENABLE 0, so no edges
    b.run(50000);
    CHECK(contains(b.logs(), "1 MPU config lost (reg 0x1A = 0x00): re-applied"));
    CHECK_EQ(b.bus.mpuRegister(0x1A), 0x01);
    CHECK_EQ(b.bus.mpuRegister(0x1B), 0x08);  // ±500 °/s
    CHECK_EQ(b.bus.mpuRegister(0x1C), 0x10);  // ±8 g
    CHECK_EQ(b.bus.mpuRegister(0x37), 0x02);
    CHECK_EQ(b.bus.mpuRegister(0x38), 0x01);
    CHECK_EQ(b.bus.magRegister(0x0A), 0x16);
    const std::vector<Frame> samples = b.samples();
    CHECK(samples.size() > 30);
    if (samples.size() < 30) {
        return;
    }
    // The silent milliseconds are a seq gap with OVERRUN on the first sample after it.
    CHECK(samples[0].payload[1] & imuSampleFlagOverrun);
    CHECK(contiguous(samples, 0));
    CHECK(b.streamer.overruns() >= 8 && b.streamer.overruns() <= 10);
    CHECK_EQ(b.lastStatus() & 0xE4, imuInfoStatusImuOk);
    b.clear();
    b.send({0x10});
    CHECK(contains(b.logs(), "1 MPU config re-applied 1 time"));
}

TEST(configuration_readback_catches_a_changed_register_while_data_flows) {
    Bench b;
    b.begin();
    b.run(10000);
    b.clear();
    b.bus.writeRegister(0x68, 0x1B, 0x00);  // GYRO_CONFIG lost; data-ready still fires
    b.run(1100000);
    CHECK(contains(b.logs(), "1 MPU config lost (reg 0x1B = 0x00): re-applied"));
    CHECK_EQ(b.bus.mpuRegister(0x1B), 0x18);
    CHECK_EQ(b.streamer.overruns(), 0u);
    b.clear();
    b.bus.writeRegister(0x0C, 0x0A, 0x00);  // the AK8963 left continuous mode
    b.run(1100000);
    CHECK(contains(b.logs(), "1 AK8963 config lost (reg 0x0A = 0x00): re-applied"));
    CHECK_EQ(b.bus.magRegister(0x0A), 0x16);
}

TEST(stall_inside_a_transfer_is_not_taken_for_a_dead_int_line) {
    Bench b;
    b.begin();
    b.run(10000);
    b.clear();
    // The loop blocks 12 ms inside poll(): the edges wait in the ISR's flag,
    // the watchdog looks once (data, no edge yet), then the edge is handed over.
    b.bus.nowUs += 12000;
    b.bus.setDataReady();
    b.streamer.poll(b.bus.nowUs);
    b.streamer.onDataReady(b.bus.nowUs - 100);
    b.streamer.poll(b.bus.nowUs);
    b.run(30000);
    CHECK(!b.streamer.intPolling());
    CHECK(b.logs().empty());
    const std::vector<Frame> samples = b.samples();
    CHECK(samples.size() == 31 && (samples[0].payload[1] & imuSampleFlagOverrun) && contiguous(samples, 0));
    CHECK_EQ(b.streamer.overruns(), 11u);
}

TEST(stalled_loop_shows_as_seq_gap_and_overrun) {
    Bench b;
    b.begin();
    b.run(10000);
    b.clear();
    // Wire blocks 16 ms: the MPU keeps sampling and INT keeps firing, but the
    // loop sees only the last edge (the ISR's flag holds one) when it runs again.
    b.bus.nowUs += 16000;
    b.bus.setDataReady();
    b.streamer.onDataReady(b.bus.nowUs);
    b.streamer.poll(b.bus.nowUs);
    b.run(5000);
    const std::vector<Frame> samples = b.samples();
    CHECK_EQ(samples.size(), 6u);
    if (samples.size() != 6) {
        return;
    }
    CHECK_EQ(u16At(samples[0].payload, 2), 10 + 15);  // 10 before, 15 lost, then this one
    CHECK(samples[0].payload[1] & imuSampleFlagOverrun);
    CHECK(contiguous(samples, 0));
    CHECK_EQ(b.streamer.overruns(), 15u);
    b.send({0x10});
    CHECK_EQ(u32At(b.infos().back().payload, 18), 15u);
    CHECK(b.logs().empty());  // a stall is a loss, not a fault of the chip
}

TEST(stalled_loop_while_polling_counts_the_same_way) {
    ImuStreamerSettings settings = imuStreamerDefaultSettings;
    settings.dataReadyInterrupt = false;
    Bench b(settings);
    b.intWired = false;
    b.begin();
    b.run(10000);
    b.clear();
    b.bus.nowUs += 12000;
    b.bus.setDataReady();
    b.streamer.poll(b.bus.nowUs);
    b.run(3000);
    const std::vector<Frame> samples = b.samples();
    CHECK(samples.size() == 4 && u16At(samples[0].payload, 2) == 10 + 11 &&
          (samples[0].payload[1] & imuSampleFlagOverrun) && contiguous(samples, 0));
}

TEST(bus_failing_mid_stream_starts_setup_over_with_a_bus_clear) {
    Bench b;
    b.begin();
    b.run(10000);
    b.clear();
    b.bus.sdaHeldPulses = 3;  // a glitch left the MPU mid-byte
    b.run(200000);
    const std::vector<std::string> logs = b.logs();
    CHECK(contains(logs, "2 I2C failing: set-up again"));
    CHECK(contains(logs, "1 I2C bus clear: SDA held low, freed after 3 SCL pulses"));
    CHECK_EQ(b.lastStatus() & 0xE4, imuInfoStatusImuOk);
    const std::vector<Frame> samples = b.samples();
    int flagged = 0;
    for (const Frame& s : samples) {
        flagged += (s.payload[1] & imuSampleFlagI2cError) ? 1 : 0;
    }
    CHECK_EQ(flagged, 10);  // busErrorLimit samples with I2C_ERROR, then set-up again
    CHECK(samples.size() > 20 && (samples.back().payload[1] & imuSampleFlagI2cError) == 0);
}
