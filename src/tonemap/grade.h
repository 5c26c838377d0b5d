/* grade.h - the look stage's default grade, shared by umbra-tonemap and the live preview. */
#ifndef UMBRA_TONEMAP_GRADE_H
#define UMBRA_TONEMAP_GRADE_H

/* Stops applied before the display transform when --exposure is not given. umbra's automatic
 * exposure (output.exposure: auto) puts an unshifted blackbody at the disk's peak temperature at
 * Y = 1; the approaching side's Doppler boost lifts the disk well above that, onto the ACES tone
 * scale's shoulder, where it washes out to near-white. One stop down is the look of the
 * documented pictures. */
#define UMB_TONEMAP_DEFAULT_EXPOSURE -1.0

#endif
