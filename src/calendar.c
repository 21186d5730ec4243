#include "calendar.h"
#include <ctype.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

const char *const CalendarTypes[] = {"standard", "proleptic_gregorian", "noleap",    "all_leap",
                                     "360_day",  "CalendarType",        "CALENDAR_", NULL};

PetscBool CalendarFromName(const char name[], CalendarType *cal)
{
  static const struct {
    const char  *name;
    CalendarType cal;
  } names[] = {
      {"standard", CALENDAR_STANDARD}, {"gregorian", CALENDAR_STANDARD}, {"proleptic_gregorian", CALENDAR_PROLEPTIC_GREGORIAN},
      {"noleap", CALENDAR_NOLEAP},     {"365_day", CALENDAR_NOLEAP},     {"all_leap", CALENDAR_ALL_LEAP},
      {"366_day", CALENDAR_ALL_LEAP},  {"360_day", CALENDAR_360_DAY},
  };
  for (size_t k = 0; k < sizeof(names) / sizeof(names[0]); k++)
    if (!strcasecmp(name, names[k].name)) {
      *cal = names[k].cal;
      return PETSC_TRUE;
    }
  return PETSC_FALSE;
}

PetscBool CalendarSame(CalendarType a, CalendarType b)
{
  PetscBool ga = (PetscBool)(a == CALENDAR_STANDARD || a == CALENDAR_PROLEPTIC_GREGORIAN);
  PetscBool gb = (PetscBool)(b == CALENDAR_STANDARD || b == CALENDAR_PROLEPTIC_GREGORIAN);
  return (PetscBool)(a == b || (ga && gb));
}

static PetscBool GregorianLeap(long y)
{
  return (PetscBool)((y % 4 == 0 && y % 100 != 0) || y % 400 == 0);
}

static int MonthLength(CalendarType cal, long y, int m)
{
  static const int len[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (cal == CALENDAR_360_DAY) return 30;
  if (m != 2) return len[m - 1];
  if (cal == CALENDAR_NOLEAP) return 28;
  if (cal == CALENDAR_ALL_LEAP) return 29;
  return GregorianLeap(y) ? 29 : 28;
}

/* Days since a fixed day of the calendar (differences alone are used). */
static double DayNumber(CalendarType cal, long y, int m, int d)
{
  static const int before[12] = {0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334};
  switch (cal) {
  case CALENDAR_NOLEAP:
    return 365.0 * y + before[m - 1] + d - 1;
  case CALENDAR_ALL_LEAP:
    return 366.0 * y + before[m - 1] + (m > 2) + d - 1;
  case CALENDAR_360_DAY:
    return 360.0 * y + 30.0 * (m - 1) + d - 1;
  default: { /* proleptic Gregorian: whole 400-year cycles of 146097 days, the year counted from March */
    long   yy  = y - (m <= 2);
    long   era = (yy >= 0 ? yy : yy - 399) / 400;
    long   yoe = yy - era * 400;
    long   doy = (153 * ((m + 9) % 12) + 2) / 5 + d - 1;
    double doe = 365.0 * yoe + yoe / 4 - yoe / 100 + doy;
    return 146097.0 * era + doe;
  }
  }
}

/* n digits or more (at most 9) at *p; the value, or -1. */
static long Digits(const char **p, int nmin)
{
  long v = 0;
  int  n = 0;
  while (isdigit((unsigned char)**p) && n < 9) v = 10 * v + (*(*p)++ - '0'), n++;
  return n >= nmin ? v : -1;
}

PetscBool CalendarParseDate(const char s[], CalendarType cal, PetscReal *seconds, const char **why)
{
  const char *p = s;
  long        y, mo, d, hh = 0, mm = 0, sign = 1;
  double      ss = 0, zone = 0;

  while (*p == ' ') p++;
  if (*p == '-' || *p == '+') sign = (*p++ == '-') ? -1 : 1;
  if ((y = Digits(&p, 1)) < 0 || *p++ != '-' || (mo = Digits(&p, 1)) < 0 || *p++ != '-' || (d = Digits(&p, 1)) < 0) {
    *why = "not a date YYYY-MM-DD";
    return PETSC_FALSE;
  }
  y *= sign;
  if (*p == 'T' || (*p == ' ' && isdigit((unsigned char)p[1]))) {
    p++;
    if ((hh = Digits(&p, 1)) < 0 || *p++ != ':' || (mm = Digits(&p, 1)) < 0) {
      *why = "a time of day that is not hh:mm[:ss]";
      return PETSC_FALSE;
    }
    if (*p == ':') {
      char *end;
      p++;
      ss = strtod(p, &end);
      if (end == p) {
        *why = "a time of day that is not hh:mm[:ss]";
        return PETSC_FALSE;
      }
      p = end;
    }
  }
  while (*p == ' ') p++;
  if (*p == 'Z' || *p == 'z')
    p++;
  else if ((*p == '+' || *p == '-') && isdigit((unsigned char)p[1])) { /* a zone offset: the date is local there */
    double zs = (*p++ == '-') ? -1 : 1;
    long   zh = Digits(&p, 1), zm = 0;
    if (*p == ':') p++, zm = Digits(&p, 1);
    if (zh < 0 || zm < 0) {
      *why = "a time zone that is not +hh:mm";
      return PETSC_FALSE;
    }
    zone = zs * (3600.0 * zh + 60.0 * zm);
  }
  while (*p == ' ') p++;
  if (*p) {
    *why = "text after the date";
    return PETSC_FALSE;
  }
  if (mo < 1 || mo > 12 || d < 1 || d > MonthLength(cal, y, (int)mo)) {
    *why = "a month or day the calendar does not have";
    return PETSC_FALSE;
  }
  if (hh > 24 || mm > 59 || !(ss >= 0 && ss < 61)) {
    *why = "an hour, minute or second out of range";
    return PETSC_FALSE;
  }
  if (cal == CALENDAR_STANDARD && (y < 1582 || (y == 1582 && (mo < 10 || (mo == 10 && d < 15))))) {
    *why = "a date before 1582-10-15, where the standard calendar is Julian (IcePIC counts it only as proleptic_gregorian)";
    return PETSC_FALSE;
  }
  *seconds = 86400.0 * DayNumber(cal, y, (int)mo, (int)d) + 3600.0 * hh + 60.0 * mm + ss - zone;
  return PETSC_TRUE;
}

PetscBool CalendarParseUnits(const char units[], CalendarType cal, PetscReal *unit_s, PetscReal *ref_s, const char **why)
{
  static const struct {
    const char *name;
    double      s;
  } unit[]      = {{"seconds", 1}, {"second", 1}, {"secs", 1},     {"sec", 1},      {"s", 1},       {"minutes", 60},
                   {"minute", 60}, {"mins", 60},  {"min", 60},     {"hours", 3600}, {"hour", 3600}, {"hrs", 3600},
                   {"hr", 3600},   {"h", 3600},   {"days", 86400}, {"day", 86400},  {"d", 86400}};
  const char *p = units, *w;
  size_t      n;

  while (*p == ' ') p++;
  for (w = p; *w && *w != ' '; w++) {}
  n = (size_t)(w - p);
  for (size_t k = 0; k < sizeof(unit) / sizeof(unit[0]); k++)
    if (strlen(unit[k].name) == n && !strncasecmp(p, unit[k].name, n)) {
      while (*w == ' ') w++;
      if (strncasecmp(w, "since", 5) || (w[5] != ' ' && w[5])) {
        *why = "no 'since' after the unit";
        return PETSC_FALSE;
      }
      *unit_s = unit[k].s;
      return CalendarParseDate(w + 5, cal, ref_s, why);
    }
  *why = "a unit other than seconds, minutes, hours or days";
  return PETSC_FALSE;
}
