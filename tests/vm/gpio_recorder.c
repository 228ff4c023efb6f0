// SPDX-License-Identifier: GPL-2.0
/*
 * A GPIO chip for stepguard's system test, for kernels without gpio-sim (Debian 12's):
 * eight output lines that keep what they are set to and log each change with the
 * kernel's monotonic time, so a test can read back the motor patterns the service drove
 * through the real character device and libgpiod:
 *
 *   gpio_recorder: line 3 = 1 at 123456789 ns
 *
 * Only the test VM loads it.
 */
#include <linux/gpio/driver.h>
#include <linux/ktime.h>
#include <linux/module.h>

#define RECORDER_LINES 8

static unsigned long recorder_values;

static int recorder_get(struct gpio_chip *chip, unsigned int offset)
{
	return test_bit(offset, &recorder_values);
}

static void recorder_set(struct gpio_chip *chip, unsigned int offset, int value)
{
	if (!!value == !!test_bit(offset, &recorder_values))
		return;
	assign_bit(offset, &recorder_values, value);
	pr_info("gpio_recorder: line %u = %d at %lld ns\n", offset, !!value,
		ktime_get_ns());
}

static int recorder_direction_output(struct gpio_chip *chip, unsigned int offset,
				     int value)
{
	recorder_set(chip, offset, value);
	return 0;
}

static int recorder_get_direction(struct gpio_chip *chip, unsigned int offset)
{
	return GPIO_LINE_DIRECTION_OUT;
}

static struct gpio_chip recorder_chip = {
	.label = "gpio-recorder",
	.owner = THIS_MODULE,
	.base = -1,
	.ngpio = RECORDER_LINES,
	.get = recorder_get,
	.set = recorder_set,
	.direction_output = recorder_direction_output,
	.get_direction = recorder_get_direction,
	.can_sleep = false,
};

static int __init recorder_init(void)
{
	return gpiochip_add_data(&recorder_chip, NULL);
}

static void __exit recorder_exit(void)
{
	gpiochip_remove(&recorder_chip);
}

module_init(recorder_init);
module_exit(recorder_exit);
MODULE_LICENSE("GPL");
MODULE_DESCRIPTION("Recording GPIO chip for stepguard's system test");
