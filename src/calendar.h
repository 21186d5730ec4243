/* Dates in the calendars of CF (the climate and forecast conventions of netCDF): a run's -start_date, and the time
 * axes of forcing files ("hours since 1900-01-01 00:00:00"), turned into seconds on one count per calendar, so that a
 * file's records are placed on the run's clock by subtraction. */
#ifndef ICEPIC_CALENDAR_H
#define ICEPIC_CALENDAR_H

#include <petscsys.h>

/* standard (= gregorian) is the proleptic Gregorian calendar from 1582-10-15 on, where the two agree; a date before it is
 * refused rather than counted in the Julian calendar. */
typedef enum {
  CALENDAR_STANDARD,
  CALENDAR_PROLEPTIC_GREGORIAN,
  CALENDAR_NOLEAP,
  CALENDAR_ALL_LEAP,
  CALENDAR_360_DAY
} CalendarType;
PETSC_INTERN const char *const CalendarTypes[];

/* The calendar a CF name means (standard, gregorian, proleptic_gregorian, noleap, 365_day, all_leap, 366_day, 360_day,
 * any case); PETSC_FALSE for a name CF does not define or IcePIC does not count (julian, none). */
PETSC_INTERN PetscBool CalendarFromName(const char name[], CalendarType *cal);
/* Two calendars that count every date the same (standard and proleptic_gregorian from 1582-10-15 on). */
PETSC_INTERN PetscBool CalendarSame(CalendarType a, CalendarType b);
/* Seconds of the date in s ("YYYY-MM-DD", then optionally "[T ]hh:mm[:ss[.f]]" and "Z" or "+hh:mm") since 0000-01-01
 * in cal; PETSC_FALSE, with why, for text that is no date or a date the calendar does not have. */
PETSC_INTERN PetscBool CalendarParseDate(const char s[], CalendarType cal, PetscReal *seconds, const char **why);
/* A CF time unit "U since DATE" (U: seconds, minutes, hours or days, their abbreviations s, min, h, d): the length of
 * one U in seconds and DATE as CalendarParseDate() counts it. */
PETSC_INTERN PetscBool CalendarParseUnits(const char units[], CalendarType cal, PetscReal *unit_s, PetscReal *ref_s,
                                          const char **why);

#endif
