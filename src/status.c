/* status.c - a short English message for every za_status. */
#include "zalpha.h"

#define ZA_STR_(x) #x
#define ZA_STR(x) ZA_STR_(x)

const char *za_status_message(za_status s)
{
    switch (s) {
    case ZA_OK:
        return "ok";
    case ZA_ERR_UNKNOWN_KEYWORD:
        return "unknown keyword";
    case ZA_ERR_COUNT:
        return "wrong number of values";
    case ZA_ERR_NUMBER:
        return "not a number";
    case ZA_ERR_RANGE:
        return "value out of range";
    case ZA_ERR_TOO_MANY_PATCHES:
        return "too many patches (limit " ZA_STR(ZA_MAX_PATCHES) ")";
    case ZA_ERR_TOO_MANY_LIGHTS:
        return "too many lights (limit " ZA_STR(ZA_MAX_LIGHTS) ")";
    case ZA_ERR_DUP_LIGHT:
        return "light name used twice";
    case ZA_ERR_BAD_NAME:
        return "bad light name";
    case ZA_ERR_NO_CAMERA:
        return "no camera in the scene";
    case ZA_ERR_DUP_KEYWORD:
        return "keyword or option given twice";
    case ZA_ERR_BAD_CAMERA:
        return "bad camera (eye at look, or up along the view)";
    case ZA_ERR_NO_PATCHES:
        return "no patches in the scene";
    case ZA_ERR_SCENE_RANGE:
        return "scene too large for the renderer's formats";
    case ZA_ERR_SINK:
        return "scanline sink failed";
    case ZA_ERR_STOPPED:
        return "stopped";
    case ZA_ERR_BUDGET:
        return "leaf budget below one leaf a patch a pass";
    }
    return "unknown status";
}
