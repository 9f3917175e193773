# Host tests, golden vectors and a Cortex-M4 compile check for the firmware.
# Everything is built under build/ (gitignored).
#
#   make test     build and run the host unit tests (g++), then check that
#                 test/vectors/ matches what the core generates
#   make vectors  regenerate test/vectors/*.hex and vectors.json (commit them)
#   make arm      compile core + sketch for Cortex-M4 against arm-shim/
#   make frame-script  build/host/imu_frame_script: frames from a text script,
#                 encoded by the core (the host's end-to-end tests play it)
#   make virtual  the virtual Teensy: core + sketch + virtual/ (host Teensy core,
#                 MPU-9250/AK8963 model) as build/virtual/imu_virtual_teensy
#   make clean    remove build/

CORE_DIR := imu_teensy/src
CORE_SRC := $(wildcard $(CORE_DIR)/*.cpp)
BUILD := build
VECTORS_DIR := test/vectors

HOST_CXX ?= g++
HOST_CXXFLAGS := -std=c++14 -Wall -Wextra -Werror -O1 -g -I$(CORE_DIR) -Itest -MMD -MP

ARM_CXX ?= arm-none-eabi-g++
ARM_SIZE ?= arm-none-eabi-size
ARM_NM ?= arm-none-eabi-nm
ARM_CXXFLAGS := -mcpu=cortex-m4 -mthumb -mfloat-abi=soft -std=gnu++14 -Os -fno-exceptions -fno-rtti \
	-ffunction-sections -fdata-sections -Wall -Werror -I$(CORE_DIR) -Iarm-shim -MMD -MP

HOST_CORE_OBJ := $(patsubst $(CORE_DIR)/%.cpp,$(BUILD)/host/core/%.o,$(CORE_SRC))
TEST_SRC := $(wildcard test/test_*.cpp)
TEST_OBJ := $(patsubst test/%.cpp,$(BUILD)/host/test/%.o,$(TEST_SRC))
ARM_CORE_OBJ := $(patsubst $(CORE_DIR)/%.cpp,$(BUILD)/arm/%.o,$(CORE_SRC))
ARM_SKETCH_OBJ := $(BUILD)/arm/imu_teensy.ino.o

VIRTUAL_SRC := $(wildcard virtual/*.cpp)
VIRTUAL_CXXFLAGS := -std=c++14 -Wall -Wextra -Werror -O1 -g -I$(CORE_DIR) -Iarm-shim -Ivirtual -MMD -MP
VIRTUAL_CORE_OBJ := $(patsubst $(CORE_DIR)/%.cpp,$(BUILD)/virtual/core/%.o,$(CORE_SRC))
VIRTUAL_OBJ := $(patsubst virtual/%.cpp,$(BUILD)/virtual/sim/%.o,$(VIRTUAL_SRC))
VIRTUAL_SKETCH_OBJ := $(BUILD)/virtual/imu_teensy.ino.o
VIRTUAL_BIN := $(BUILD)/virtual/imu_virtual_teensy

.PHONY: all test vectors check-vectors arm virtual frame-script clean
all: test arm virtual

test: $(BUILD)/host/imu_tests check-vectors
	./$(BUILD)/host/imu_tests

$(BUILD)/host/imu_tests: $(TEST_OBJ) $(HOST_CORE_OBJ)
	$(HOST_CXX) $(HOST_CXXFLAGS) -o $@ $^

$(BUILD)/host/gen_vectors: $(BUILD)/host/test/gen_vectors.o $(HOST_CORE_OBJ)
	$(HOST_CXX) $(HOST_CXXFLAGS) -o $@ $^

$(BUILD)/host/core/%.o: $(CORE_DIR)/%.cpp
	@mkdir -p $(dir $@)
	$(HOST_CXX) $(HOST_CXXFLAGS) -c $< -o $@

$(BUILD)/host/test/%.o: test/%.cpp
	@mkdir -p $(dir $@)
	$(HOST_CXX) $(HOST_CXXFLAGS) -c $< -o $@

frame-script: $(BUILD)/host/imu_frame_script

$(BUILD)/host/imu_frame_script: $(BUILD)/host/test/frame_script.o $(HOST_CORE_OBJ)
	$(HOST_CXX) $(HOST_CXXFLAGS) -o $@ $^

vectors: $(BUILD)/host/gen_vectors
	@mkdir -p $(VECTORS_DIR)
	./$(BUILD)/host/gen_vectors $(VECTORS_DIR)

# The committed vectors must be what the current core produces.
check-frame-script: $(BUILD)/host/imu_frame_script

$(BUILD)/host/imu_frame_script: $(BUILD)/host/test/frame_script.o $(HOST_CORE_OBJ)
	$(HOST_CXX) $(HOST_CXXFLAGS) -o $@ $^

vectors: $(BUILD)/host/gen_vectors
	@rm -rf $(BUILD)/vectors && mkdir -p $(BUILD)/vectors
	./$(BUILD)/host/gen_vectors $(BUILD)/vectors
	@diff -r -x vectors.md $(BUILD)/vectors $(VECTORS_DIR) \
		|| { echo "test/vectors/ is stale: run 'make -C firmware vectors' and commit it"; exit 1; }

arm: $(ARM_CORE_OBJ) $(ARM_SKETCH_OBJ)
	$(ARM_SIZE) $^
	@# The core must not pull in the heap or C++ runtime allocation.
	@! $(ARM_NM) -u $(ARM_CORE_OBJ) | grep -E ' (malloc|calloc|realloc|free|_Znwj|_Znaj|_ZdlPv.*|_ZdaPv.*)$$' \
		|| { echo "core references the heap"; exit 1; }

$(BUILD)/arm/%.o: $(CORE_DIR)/%.cpp
	@mkdir -p $(dir $@)
	$(ARM_CXX) $(ARM_CXXFLAGS) -c $< -o $@

# The Arduino IDE compiles the .ino as C++; so does this check.
$(ARM_SKETCH_OBJ): imu_teensy/imu_teensy.ino
	@mkdir -p $(dir $@)
	$(ARM_CXX) $(ARM_CXXFLAGS) -x c++ -c $< -o $@

virtual: $(VIRTUAL_BIN)

$(VIRTUAL_BIN): $(VIRTUAL_CORE_OBJ) $(VIRTUAL_SKETCH_OBJ) $(VIRTUAL_OBJ)
	$(HOST_CXX) $(VIRTUAL_CXXFLAGS) -o $@ $^

$(BUILD)/virtual/core/%.o: $(CORE_DIR)/%.cpp
	@mkdir -p $(dir $@)
	$(HOST_CXX) $(VIRTUAL_CXXFLAGS) -c $< -o $@

$(BUILD)/virtual/sim/%.o: virtual/%.cpp
	@mkdir -p $(dir $@)
	$(HOST_CXX) $(VIRTUAL_CXXFLAGS) -c $< -o $@

# The same sketch as on the board, compiled as C++ against arm-shim/ (implemented by virtual/).
$(VIRTUAL_SKETCH_OBJ): imu_teensy/imu_teensy.ino
	@mkdir -p $(dir $@)
	$(HOST_CXX) $(VIRTUAL_CXXFLAGS) -x c++ -c $< -o $@

clean:
	rm -rf $(BUILD)

-include $(wildcard $(BUILD)/host/*/*.d $(BUILD)/arm/*.d $(BUILD)/virtual/*.d $(BUILD)/virtual/*/*.d)
