/**
 * @file ImuTest.h
 * @brief A minimal self-registering test harness, so the host tests build with
 * nothing but g++. TEST(name) defines a test; CHECK/CHECK_EQ record a failure
 * and carry on, so one run reports every broken expectation.
 */

#ifndef IMU_TEST_H
#define IMU_TEST_H

#include <cstdio>

namespace imutest {

struct TestCase {
    const char* name;
    void (*function)();
    TestCase* next;
};

TestCase*& registry();
int& failures();  // failed checks in the running test

struct Registrar {
    Registrar(TestCase* test) {
        test->next = registry();
        registry() = test;
    }
};

void reportFailure(const char* file, int line, const char* expression);

template <typename A, typename B>
void checkEqual(const A& actual, const B& expected, const char* file, int line, const char* text) {
    if (!(actual == expected)) {
        std::printf("  %s:%d: CHECK_EQ(%s): got %lld, expected %lld\n", file, line, text,
                    static_cast<long long>(actual), static_cast<long long>(expected));
        failures()++;
    }
}

}  // namespace imutest

#define TEST(name)                                                                  \
    static void test_##name();                                                      \
    static imutest::TestCase testCase_##name = {#name, test_##name, nullptr};       \
    static imutest::Registrar testRegistrar_##name(&testCase_##name);               \
    static void test_##name()

#define CHECK(condition)                                                  \
    do {                                                                  \
        if (!(condition)) {                                               \
            imutest::reportFailure(__FILE__, __LINE__, #condition);       \
        }                                                                 \
    } while (0)

#define CHECK_EQ(actual, expected) \
    imutest::checkEqual((actual), (expected), __FILE__, __LINE__, #actual ", " #expected)

#endif
