/* fuzz_keys.c - the terminal key decoder on any bytes.
 *
 * Properties: every byte gives an action in range; and the decoder never
 * gets stuck: after any input, '~' ends whatever sequence is open (a CSI
 * final byte, a key after a lone ESC or after ESC O, or nothing) and the
 * 'q' after it is quit. */
#include "fuzz.h"
#include "key_input.h"

int fuzz_keys(const uint8_t *data, size_t size)
{
    fb_key_decoder d;

    fb_key_decoder_init(&d);
    for (size_t i = 0; i < size; i++) {
        fb_action a = fb_key_decoder_feed(&d, data[i]);
        FUZZ_CHECK(a >= FB_ACT_NONE && a < FB_ACT_COUNT);
    }
    FUZZ_CHECK(fb_key_decoder_feed(&d, '~') == FB_ACT_NONE);
    FUZZ_CHECK(fb_key_decoder_feed(&d, 'q') == FB_ACT_QUIT);
    return 0;
}
